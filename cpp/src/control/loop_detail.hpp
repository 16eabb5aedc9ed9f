#pragma once
// What the control loop's units share: the checks of time windows and joint indices in their
// options, the window test and fault bits (private to the control layer).
#include <cmath>
#include <cstdint>
#include <string>

#include "psofnn/common.hpp"
#include "psofnn/control/fault.hpp"

namespace psofnn::control_detail {

inline std::string indexed(const std::string& where, std::size_t i) { return where + "[" + std::to_string(i) + "]"; }

inline void require_window(double start, double stop, const std::string& where) {
  require_finite(start, where + ".start");
  require(!std::isnan(stop) && stop > start, where + ".stop", "must be > start", stop);
}

inline void require_joint(int joint, int dof, bool allow_all, const std::string& where) {
  require((allow_all && joint == -1) || (joint >= 0 && joint < dof), where + ".joint",
          std::string("must be in [0, ") + std::to_string(dof) + ")" + (allow_all ? " or all" : ""), joint);
}

// Whether t lies in the window start <= t < stop.
inline bool active(double t, double start, double stop) { return t >= start && t < stop; }

constexpr std::int32_t bit(FaultCode code) { return static_cast<std::int32_t>(code); }

}  // namespace psofnn::control_detail
