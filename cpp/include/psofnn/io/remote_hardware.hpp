#pragma once
//! A robot in another process, behind a transport: the loop's side (RemoteHardware, a Hardware that
//! asks over the link) and the robot's side (serve_robot, which answers with any Hardware, for
//! instance a SimulatedWorld, so that a loop in one process runs psofnn's plant in another).
#include <cstdint>
#include <functional>
#include <memory>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/control/hardware.hpp"
#include "psofnn/io/transport.hpp"

namespace psofnn::io {

//! What crossed a link that should not have.
struct LinkCounts {
  std::int64_t requests = 0;  //!< requests sent [-]
  std::int64_t lost = 0;      //!< requests whose reply did not come within the timeout [-]
  std::int64_t late = 0;      //!< replies discarded for answering an earlier request [-]
  std::int64_t corrupt = 0;   //!< packets discarded as not well-formed (docs/file-formats.md) [-]
};

//! The robot at the other end of `transport`, in lock step: each read and write is a request that
//! waits for its reply. Allocation-free after construction; read and write never throw.
class RemoteHardware final : public Hardware {
 public:
  //! A robot of model's dof; each request waits up to `timeout` [s] (> 0) for its reply.
  RemoteHardware(const RobotModel& model, std::unique_ptr<Transport> transport, double timeout);

  int dof() const override { return n_; }
  //! Throws FailureError when the robot does not answer in time, or has another dof.
  void reset(const VectorJ& q_start, VectorJ& q, VectorJ& theta) override;
  //! A reply that does not come in time (or only corrupt or late ones) is a sample in which no value
  //! arrived: the loop's checks fault (sensor_missing) and its safe state takes over.
  void read(double t, EncoderSample& sample) noexcept override;
  //! Lost when the robot does not confirm in time; otherwise the robot's own status.
  HardwareStatus write(double t, double period, const HardwareCommand& command) noexcept override;
  //! The state the robot reported with its last sample; the placements from its link angles.
  void record(LoopLog& log, int k) noexcept override;

  const LinkCounts& counts() const { return counts_; }
  std::string endpoint() const { return transport_->endpoint(); }

 private:
  bool request(PacketKind reply_kind, double timeout) noexcept;

  int n_;
  std::unique_ptr<Transport> transport_;
  double timeout_;
  Dynamics dynamics_;
  Packet out_, in_;
  PacketBytes bytes_{};
  VectorJ q_, qd_, theta_;  // the state of the last sample
  LinkCounts counts_;
};

//! Answers a loop's requests arriving on `transport` with `robot` until keep_going() returns false
//! (asked after each request, and at least every 0.1 s). Requests before the first Reset, of another
//! dof, or corrupt get no reply. When a run's loop goes silent for `watchdog` [s] (inf: never), the
//! robot is sent zero torque with every brake engaged, once, as a robot's own controller does when its
//! commands stop. Returns the requests answered.
std::int64_t serve_robot(Hardware& robot, Transport& transport, double watchdog,
                         const std::function<bool()>& keep_going);

}  // namespace psofnn::io
