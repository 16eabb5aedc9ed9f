#include "psofnn/io/fnn_file.hpp"

namespace psofnn::io {

namespace {

int read_size(const Key& key, int limit) {
  const long long v = key.integer();
  if (v < 1 || v > limit) key.fail("must be in [1, " + std::to_string(limit) + "], got " + std::to_string(v));
  return static_cast<int>(v);
}

}  // namespace

FuzzyNeuralNetwork read_fnn(const Key& key) {
  key.map({"inputs", "rules", "outputs", "seed", "width_floor", "centres", "widths", "weights"});
  const int inputs = read_size(key.required("inputs"), kMaxFnnSide);
  const int rules = read_size(key.required("rules"), kMaxFnnRules);
  const int outputs = read_size(key.required("outputs"), kMaxFnnSide);
  const long long nm = static_cast<long long>(inputs) * rules;
  const long long count = 2 * nm + static_cast<long long>(rules) * outputs;
  if (count > kMaxFnnParameters) {
    key["rules"].fail("the network would have " + std::to_string(count) + " parameters, more than the limit of " +
                      std::to_string(kMaxFnnParameters));
  }
  FuzzyNeuralNetwork network(inputs, rules, outputs, key.has("seed") ? key["seed"].seed() : 0);
  if (key.has("width_floor")) {
    located(key["width_floor"].path(), [&] {
      network.set_width_floor(key["width_floor"].number());
      return 0;
    });
  }
  Eigen::VectorXd p(count);
  Eigen::Index offset = 0;
  for (const auto& [name, size] : {std::pair<const char*, long long>{"centres", nm}, {"widths", nm},
                                   {"weights", static_cast<long long>(rules) * outputs}}) {
    p.segment(offset, size) = key.required(name).numbers(static_cast<std::size_t>(size));
    offset += size;
  }
  located(key.path().empty() ? std::string("network") : key.path(), [&] {
    network.set_parameters(p);
    return 0;
  });
  return network;
}

YAML::Node write_fnn(const FuzzyNeuralNetwork& network) {
  const auto flat = [](const auto& block) {
    return list_node(Eigen::Map<const Eigen::VectorXd>(block.data(), block.size()));
  };
  YAML::Node node(YAML::NodeType::Map);
  node["inputs"] = network.inputs();
  node["rules"] = network.rules();
  node["outputs"] = network.outputs();
  node["seed"] = network.seed();
  node["width_floor"] = number_node(network.width_floor());
  node["centres"] = flat(network.centres());
  node["widths"] = flat(network.widths());
  node["weights"] = flat(network.weights());
  return node;
}

FuzzyNeuralNetwork parse_fnn(std::string_view text, std::string_view source) {
  return read_fnn(Key(parse_yaml(text, source), std::string(source)));
}

std::string fnn_to_yaml(const FuzzyNeuralNetwork& network) { return emit_yaml(write_fnn(network)); }

}  // namespace psofnn::io
