#pragma once
// The Python face of option structs, shared by the control and planner bindings: keyword
// constructors, tables of member fields as properties, and the loop's lists in the config's format.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/control/disturbances.hpp"
#include "psofnn/control/option_fields.hpp"

namespace psofnn::python {

//! Sets every keyword as an attribute, so the keywords and the attributes are the same names.
void set_keywords(pybind11::object self, const pybind11::kwargs& kwargs);

//! T(**keywords): T's defaults, then set_keywords.
template <typename T>
auto keyword_init() {
  return pybind11::init([](const pybind11::kwargs& kwargs) {
    auto self = pybind11::cast(T());
    set_keywords(self, kwargs);
    return self.template cast<T>();
  });
}

//! One property per (name, member) of `table`: get(object, member) reads it, set(object, member,
//! value, name) writes a Value.
template <typename Value, typename Class, typename Member, std::size_t N, typename Get, typename Set>
void def_member_table(pybind11::class_<Class>& c, const std::pair<const char*, Member> (&table)[N], Get get, Set set,
                      const char* doc) {
  for (const auto& [name, member] : table) {
    const std::string label = name;
    c.def_property(
        name, [get, member = member](const Class& o) { return get(o, member); },
        [set, member = member, label](Class& o, const Value& v) { set(o, member, v, label); }, doc);
  }
}

//! A field of Class with its Python name and docstring.
template <typename Class, typename V>
using DocField = std::tuple<const char*, V Class::*, const char*>;

//! One read-write attribute per field of `table`.
template <typename Class, typename V, std::size_t N>
void def_readwrite_table(pybind11::class_<Class>& c, const DocField<Class, V> (&table)[N]) {
  for (const auto& [name, field, doc] : table) c.def_readwrite(name, field, doc);
}

//! "Name(attribute=value, ...)" over every property of self's class, in definition order.
std::string properties_repr(const pybind11::object& self);

//! The Python class of an options struct: keywords set its attributes, `numbers` are read-write
//! attributes, and its repr shows every property.
template <typename T, typename V, std::size_t N>
pybind11::class_<T> options_class(pybind11::module_& m, const char* name, const char* doc,
                                  const DocField<T, V> (&numbers)[N]) {
  pybind11::class_<T> c(m, name, doc);
  c.def(keyword_init<T>()).def("__repr__", &properties_repr);
  def_readwrite_table(c, numbers);
  return c;
}

//! A vector of two-number items (RippleTerm, PayloadChange, ...) as a list of (first, second) tuples.
template <typename Class, typename Item>
void def_pair_list(pybind11::class_<Class>& c, const char* name, std::vector<Item> Class::*list, double Item::*first,
                   double Item::*second, const char* doc) {
  c.def_property(
      name,
      [=](const Class& o) {
        std::vector<std::pair<double, double>> out;
        for (const Item& item : o.*list) out.emplace_back(item.*first, item.*second);
        return out;
      },
      [=](Class& o, const std::vector<std::pair<double, double>>& pairs) {
        (o.*list).clear();
        for (const auto& [a, b] : pairs) {
          Item item;
          item.*first = a;
          item.*second = b;
          (o.*list).push_back(item);
        }
      },
      doc);
}

//! A joint vector as None (empty: the owner's default) or its values.
std::optional<VectorJ> optional_vector(const VectorJ& v);
//! None -> empty; else 1 to kMaxDof values (InvalidInputError naming `name`).
VectorJ vector_from(const std::optional<Eigen::VectorXd>& v, const std::string& name);

//! A joint-vector member as a property taking None or values.
template <typename Class>
void def_joint_vector(pybind11::class_<Class>& c, const char* name, VectorJ Class::*member, const char* doc) {
  const std::string label = name;
  c.def_property(
      name, [member](const Class& o) { return optional_vector(o.*member); },
      [member, label](Class& o, const std::optional<Eigen::VectorXd>& v) { o.*member = vector_from(v, label); }, doc);
}

//! One property per field of T::fields() whose key is a name (dotted keys lie in nested objects that
//! bind themselves): a joint vector takes None or values; the doc is the field's.
template <typename T>
void def_fields(pybind11::class_<T>& c) {
  for (const OptionField<T>& f : T::fields()) {
    const std::string key = f.key;
    if (key.find('.') != std::string::npos) continue;
    std::visit(
        [&](auto get) {
          // The accessors take a mutable options object; a getter only reads through it.
          const auto read = [get](const T& o) -> decltype(auto) { return get(const_cast<T&>(o)); };
          using Value = std::decay_t<decltype(get(std::declval<T&>()))>;
          if constexpr (std::is_same_v<Value, VectorJ>) {
            c.def_property(
                f.key, [read](const T& o) { return optional_vector(read(o)); },
                [get, key](T& o, const std::optional<Eigen::VectorXd>& v) { get(o) = vector_from(v, key); }, f.doc);
          } else {
            c.def_property(
                f.key, [read](const T& o) { return read(o); }, [get](T& o, Value v) { get(o) = v; }, f.doc);
          }
        },
        f.value);
  }
}

//! The Python class of an options struct with a field table: keywords set its attributes, one
//! property per field, and its repr shows every property.
template <typename T>
pybind11::class_<T> fields_class(pybind11::module_& m, const char* name, const char* doc) {
  pybind11::class_<T> c(m, name, doc);
  c.def(keyword_init<T>()).def("__repr__", &properties_repr);
  def_fields(c);
  return c;
}

//! Joint-vector members of `table` as properties taking None or values, each with its docstring.
template <typename Class, std::size_t N>
void def_joint_vectors(pybind11::class_<Class>& c, const DocField<Class, VectorJ> (&table)[N]) {
  for (const auto& [name, member, doc] : table) def_joint_vector(c, name, member, doc);
}

//! The loop options of one config key given as a Python value (e.g. "faults", a list), read by the
//! loop config reader for up to kMaxDof joints; the owner's validate() checks them against its robot.
LoopOptions loop_key_from(const char* key, const pybind11::object& value, int dof);
//! Torque disturbances as dicts with the loop config's keys (type, amplitude, ..., side).
pybind11::list torques_list(const std::vector<TorqueDisturbance>& torques);
//! A Python mapping in the loop config's `disturbances:` format, read and validated by the loop
//! config reader, so both accept the same keys and give the same errors.
DisturbanceOptions disturbances_from(const pybind11::object& value, int dof);

}  // namespace psofnn::python
