#include "psofnn/control/simulated_world.hpp"

#include <algorithm>

#include "loop_detail.hpp"

namespace psofnn {

namespace {

std::vector<PayloadChange> in_time_order(std::vector<PayloadChange> changes) {
  std::stable_sort(changes.begin(), changes.end(),
                   [](const PayloadChange& a, const PayloadChange& b) { return a.time < b.time; });
  return changes;
}

const PlantOptions& validated(const PlantOptions& plant, const std::vector<SensorFault>& faults,
                              const DisturbanceOptions& disturbances, int dof) {
  plant.validate(dof, "plant");
  for (std::size_t i = 0; i < faults.size(); ++i) faults[i].validate(dof, control_detail::indexed("faults", i));
  disturbances.validate(dof);
  return plant;
}

}  // namespace

SimulatedWorld::SimulatedWorld(const RobotModel& model, const PlantOptions& plant, const SensorOptions& sensors,
                               const std::vector<SensorFault>& faults, const DisturbanceOptions& disturbances)
    : plant_(model, validated(plant, faults, disturbances, model.dof())),
      sensors_(sensors, faults, model.springs().flexible),
      disturbance_(disturbances.torques, disturbances.seed, model.dof()),
      payload_changes_(in_time_order(disturbances.payload_changes)) {
  for (const PayloadChange& change : payload_changes_) payload_variants_.push_back(plant_.prepare_payload(change.mass));
}

void SimulatedWorld::reset(const VectorJ& q_start, VectorJ& q, VectorJ& theta) {
  plant_.reset(q_start);
  sensors_.reset(plant_.q(), plant_.theta());
  disturbance_.reset();
  next_payload_ = 0;
  q = plant_.q();
  theta = plant_.theta();
}

void SimulatedWorld::read(double t, EncoderSample& sample) noexcept {
  while (next_payload_ < payload_variants_.size() && t >= payload_changes_[next_payload_].time) {
    plant_.select_payload(payload_variants_[next_payload_++]);
  }
  sensors_.read(t, plant_.q(), plant_.theta(), sample);
}

HardwareStatus SimulatedWorld::write(double t, double period, const HardwareCommand& command) noexcept {
  for (int j = 0; j < plant_.dof(); ++j) {
    if (command.brake[j]) plant_.engage_brake(j);
  }
  disturbance_.sample(t);
  const PlantStatus status = plant_.advance(command.tau, disturbance_.motor(), disturbance_.link(), period);
  return status == PlantStatus::Ok ? HardwareStatus::Ok : HardwareStatus::Diverged;
}

void SimulatedWorld::record(LoopLog& log, int k) noexcept {
  log.q.row(k) = plant_.q().transpose();
  log.qd.row(k) = plant_.qd().transpose();
  log.theta.row(k) = plant_.theta().transpose();
  record_placements(plant_.dynamics(), plant_.q(), log, k);  // the plant's own: its next dynamics call reuses them
}

}  // namespace psofnn
