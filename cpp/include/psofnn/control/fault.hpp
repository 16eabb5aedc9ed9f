#pragma once
//! The faults the control loop detects, one bit each.
#include <cstdint>

#include "psofnn/common.hpp"

namespace psofnn {

//! Faults the loop detects; a cycle's entry in LoopLog::faults is the OR of these bits.
enum class FaultCode : std::int32_t {
  None = 0,
  SensorNan = 1,        //!< an encoder gave NaN or infinity
  SensorMissing = 2,    //!< an encoder gave no value
  ControllerNan = 4,    //!< the controller returned a non-finite torque
  ControllerLimit = 8,  //!< the controller returned a torque beyond tau_max
  PlantDiverged = 16,   //!< the plant integration diverged (non-finite or over-speed)
  JointLimit = 32,      //!< a measured link angle left [q_min, q_max]
  SensorStuck = 64,     //!< an encoder repeated its value while the joint's torque stayed large
  SensorImplausible = 128,  //!< motor and link encoders disagree beyond what the spring can deflect
  OverSpeed = 256,      //!< a measured link speed exceeded safety.speed_limit qd_max
  TrackingError = 512,  //!< a measured link angle left the reference by more than safety.tracking_limit
  Saturation = 1024,    //!< a joint's command stayed at +-tau_max for safety.saturation_time
  HardwareLost = 2048,  //!< the robot did not confirm a command in time: the loop halts
};
inline constexpr Named<FaultCode> kFaultCodeNames[] = {
    {"none", FaultCode::None},
    {"sensor_nan", FaultCode::SensorNan},
    {"sensor_missing", FaultCode::SensorMissing},
    {"controller_nan", FaultCode::ControllerNan},
    {"controller_limit", FaultCode::ControllerLimit},
    {"plant_diverged", FaultCode::PlantDiverged},
    {"joint_limit", FaultCode::JointLimit},
    {"sensor_stuck", FaultCode::SensorStuck},
    {"sensor_implausible", FaultCode::SensorImplausible},
    {"over_speed", FaultCode::OverSpeed},
    {"tracking_error", FaultCode::TrackingError},
    {"saturation", FaultCode::Saturation},
    {"hardware_lost", FaultCode::HardwareLost}};

//! Human-readable name of one fault bit ("sensor_nan", ...), "none" for None.
inline const char* fault_name(FaultCode code) { return name_of(kFaultCodeNames, code); }

}  // namespace psofnn
