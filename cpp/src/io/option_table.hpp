#pragma once
// An options struct's field table (control/option_fields.hpp) as a YAML map: its reader, its writer and
// its list of valid keys, for every struct that has a table (private to the io layer).
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "psofnn/control/option_fields.hpp"
#include "psofnn/io/yaml.hpp"

namespace psofnn::io::option_table {

// An option field's key split at its dot: the map it lies in ("" for the controller's own) and its name.
inline std::pair<std::string_view, std::string_view> split_key(std::string_view key) {
  const std::size_t dot = key.find('.');
  if (dot == std::string_view::npos) return {{}, key};
  return {key.substr(0, dot), key.substr(dot + 1)};
}

// The keys of an options map: `leading`, the first part of every field key, then `extra`; and the
// keys of each nested map. Key::map checks them.
template <typename Options>
void check_keys(const Key& key, std::vector<std::string_view> leading, std::vector<std::string_view> extra = {}) {
  std::vector<std::string_view> own = std::move(leading);
  std::vector<std::pair<std::string_view, std::vector<std::string_view>>> maps;
  for (const OptionField<Options>& f : Options::fields()) {
    const auto [map, name] = split_key(f.key);
    if (map.empty()) {
      own.push_back(name);
      continue;
    }
    if (maps.empty() || maps.back().first != map) {
      own.push_back(map);
      maps.push_back({map, {}});
    }
    maps.back().second.push_back(name);
  }
  own.insert(own.end(), extra.begin(), extra.end());
  key.map(own);
  for (const auto& [map, names] : maps) {
    if (key.has(map)) key[map].map(names);
  }
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// The fields of Options from `key` (for a dof-joint robot) into `options`, as its table says.
template <typename Options>
void read_fields(const Key& key, int dof, Options& options) {
  using Field = OptionField<Options>;
  for (const Field& f : Options::fields()) {
    const auto [map, name] = split_key(f.key);
    const Key where = map.empty() ? key : key[map];
    if (!where.has(name)) {
      if (f.absent == Absent::Required) where.required(name);
      if (const auto* joints = std::get_if<typename Field::Joints>(&f.value)) {
        if (f.absent == Absent::Zeros) (*joints)(options) = VectorJ::Zero(dof);
        if (f.absent == Absent::Empty) (*joints)(options).resize(0);
      }
      continue;
    }
    const Key value = where[name];
    std::visit(Overloaded{[&](typename Field::Joints get) { get(options) = value.joints(dof); },
                          [&](typename Field::Number get) { get(options) = value.number(); },
                          [&](typename Field::Flag get) { get(options) = value.boolean(); },
                          [&](typename Field::Integer get) { get(options) = value.small_integer(); },
                          [&](typename Field::Seed get) { get(options) = value.seed(); }},
               f.value);
  }
}

template <typename T>
bool same(const T& a, const T& b) {
  return a == b;
}
inline bool same(const VectorJ& a, const VectorJ& b) { return a.size() == b.size() && a == b; }

// The fields of `options` into `node` in the table's order (nested maps flow-style); an empty
// optional vector and a quiet field at its default are left out.
template <typename Options>
void write_fields(YAML::Node& node, Options options) {
  using Field = OptionField<Options>;
  Options defaults{};
  for (const Field& f : Options::fields()) {
    if (f.absent == Absent::Quiet && std::visit([&](auto get) { return same(get(options), get(defaults)); }, f.value)) {
      continue;
    }
    const auto [map, name] = split_key(f.key);
    const std::string map_key(map);
    if (!map.empty() && !node[map_key]) {
      YAML::Node nested(YAML::NodeType::Map);
      nested.SetStyle(YAML::EmitterStyle::Flow);
      node[map_key] = nested;
    }
    // Initialized, never assigned: assigning a YAML::Node replaces the node it refers to.
    YAML::Node target = map.empty() ? node : node[map_key];
    const std::string key(name);
    std::visit(Overloaded{[&](typename Field::Joints get) {
                            if (get(options).size() > 0 || f.absent != Absent::Empty) target[key] = list_node(get(options));
                          },
                          [&](typename Field::Number get) { target[key] = number_node(get(options)); },
                          [&](auto get) { target[key] = get(options); }},
               f.value);
  }
}

}  // namespace psofnn::io::option_table
