#pragma once
//! An options struct as one table of named fields: io reads, writes and lists the valid keys of every
//! controller and of the loop's plant, sensors and safety from their tables, so a new controller
//! brings a table, not a parser.
#include <cstdint>
#include <variant>

#include "psofnn/common.hpp"

namespace psofnn {

//! What a field holds when its key is absent.
enum class Absent {
  Required,  //!< the key must be given
  Default,   //!< the spec's default
  Zeros,     //!< a joint vector of zeros
  Empty,     //!< an empty joint vector: the feature is off (a writer leaves the key out)
  Quiet,     //!< the spec's default, which a writer leaves out (a rarely used key)
};

//! One field of a spec: its key (a dotted key "a.b" lies in the map `a`), where its value lives,
//! what it holds when absent, and its one-line description with units (the Python attribute's doc).
template <typename Spec>
struct OptionField {
  using Joints = VectorJ& (*)(Spec&);  //!< one number per joint
  using Number = double& (*)(Spec&);
  using Flag = bool& (*)(Spec&);
  using Integer = int& (*)(Spec&);            //!< a whole number that fits 32 bits
  using Seed = std::uint64_t& (*)(Spec&);     //!< a random stream, a whole number >= 0

  const char* key;                                          //!< "kp", "learning.leakage", ...
  std::variant<Joints, Number, Flag, Integer, Seed> value;  //!< the field's value in a spec
  Absent absent = Absent::Default;           //!< what an absent key reads as
  const char* doc = "";                      //!< "motor-side proportional gain [N m/rad]", ...
};

}  // namespace psofnn
