#include "psofnn/io/remote_hardware.hpp"

#include <chrono>
#include <cmath>

namespace psofnn::io {

namespace {

constexpr double kServePoll = 0.1;     // how often serve_robot asks keep_going while idle [s]

std::uint16_t bits(const JointFlags& flags) {
  std::uint16_t b = 0;
  for (int j = 0; j < flags.size(); ++j) b |= static_cast<std::uint16_t>(flags[j] ? 1u << j : 0u);
  return b;
}

void unpack_bits(std::uint16_t b, JointFlags& flags) {
  for (int j = 0; j < flags.size(); ++j) flags[j] = (b >> j) & 1u;
}

template <typename Vector>
void pack_row(const Vector& v, std::array<double, kPacketJoints>& row) {
  for (int j = 0; j < v.size(); ++j) row[j] = v[j];
}

void unpack_row(const std::array<double, kPacketJoints>& row, VectorJ& v) {
  for (int j = 0; j < v.size(); ++j) v[j] = row[j];
}

}  // namespace

RemoteHardware::RemoteHardware(const RobotModel& model, std::unique_ptr<Transport> transport, double timeout)
    : n_(model.dof()), transport_(std::move(transport)), timeout_(timeout), dynamics_(model) {
  if (!transport_) throw InvalidInputError("hardware: a transport must be given");
  require(std::isfinite(timeout) && timeout > 0.0, "hardware.timeout", "must be finite and > 0 s", timeout);
  out_.dof = n_;
  for (VectorJ* v : {&q_, &qd_, &theta_}) v->setZero(n_);
}

// Sends out_ as the next request; true once its reply (same sequence, `reply_kind`) is in in_.
bool RemoteHardware::request(PacketKind reply_kind, double timeout) noexcept {
  out_.sequence = static_cast<std::uint32_t>(++counts_.requests);
  write_packet(out_, bytes_);
  if (!transport_->send(bytes_)) {
    ++counts_.lost;
    return false;
  }
  // A reply to an earlier request (one that came after its timeout) is passed over, as is a corrupt
  // packet; the timeout counts from the request.
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    const double left = timeout - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::size_t size = left > 0.0 ? transport_->receive(bytes_, left) : 0;
    if (size == 0) {
      ++counts_.lost;
      return false;
    }
    if (read_packet(bytes_.data(), size, in_) != PacketError::None) {
      ++counts_.corrupt;
    } else if (in_.sequence != out_.sequence || in_.kind != reply_kind) {
      ++counts_.late;
    } else {
      return true;
    }
  }
}

void RemoteHardware::reset(const VectorJ& q_start, VectorJ& q, VectorJ& theta) {
  out_.kind = PacketKind::Reset;
  pack_row(q_start, out_.rows[0]);
  if (!request(PacketKind::ResetReply, timeout_)) {
    throw FailureError("hardware: the robot at " + endpoint() + " did not answer a reset within the timeout (" +
                       format_value(timeout_) + " s)");
  }
  if (in_.dof != n_) {
    throw FailureError("hardware: the robot at " + endpoint() + " has " + std::to_string(in_.dof) +
                       " joints, the model " + std::to_string(n_));
  }
  q.resize(n_);
  theta.resize(n_);
  unpack_row(in_.rows[0], q);
  unpack_row(in_.rows[1], theta);
  q_ = q;
  qd_.setZero();
  theta_ = theta;
}

void RemoteHardware::read(double t, EncoderSample& sample) noexcept {
  out_.kind = PacketKind::Read;
  out_.t = t;
  if (!request(PacketKind::Sample, timeout_)) {
    sample.link_arrived.setConstant(false);
    sample.motor_arrived.setConstant(false);
    return;
  }
  unpack_row(in_.rows[0], sample.q);
  unpack_row(in_.rows[1], sample.theta);
  unpack_bits(in_.link_arrived, sample.link_arrived);
  unpack_bits(in_.motor_arrived, sample.motor_arrived);
  unpack_row(in_.rows[2], q_);
  unpack_row(in_.rows[3], qd_);
  unpack_row(in_.rows[4], theta_);
}

HardwareStatus RemoteHardware::write(double t, double period, const HardwareCommand& command) noexcept {
  out_.kind = PacketKind::Write;
  out_.t = t;
  out_.period = period;
  pack_row(command.tau, out_.rows[0]);
  out_.brake = bits(command.brake);
  if (!request(PacketKind::WriteReply, timeout_)) return HardwareStatus::Lost;
  return in_.status == static_cast<std::uint16_t>(HardwareStatus::Ok) ? HardwareStatus::Ok : HardwareStatus::Diverged;
}

void RemoteHardware::record(LoopLog& log, int k) noexcept {
  log.q.row(k) = q_.transpose();
  log.qd.row(k) = qd_.transpose();
  log.theta.row(k) = theta_.transpose();
  record_placements(dynamics_, q_, log, k);
}

// ---- the robot's side -----------------------------------------------------------------------------

namespace {

// The robot's answers, with the workspaces they need.
class Server {
 public:
  explicit Server(Hardware& robot)
      : robot_(robot), n_(robot.dof()), sample_(n_), command_(n_), state_(n_, 1, 1.0) {
    for (VectorJ* v : {&q_start_, &q_, &theta_}) v->setZero(n_);
  }

  // Fills `reply` for `request`; false when it gets none.
  bool answer(const Packet& request, Packet& reply) {
    reply = Packet();
    reply.sequence = request.sequence;
    reply.dof = n_;
    reply.t = request.t;
    if (request.kind == PacketKind::Reset) {
      reply.kind = PacketKind::ResetReply;
      if (request.dof != n_) return true;  // the loop reads the robot's dof and refuses
      unpack_row(request.rows[0], q_start_);
      robot_.reset(q_start_, q_, theta_);
      pack_row(q_, reply.rows[0]);
      pack_row(theta_, reply.rows[1]);
      running_ = true;
      return true;
    }
    if (!running_ || request.dof != n_) return false;
    if (request.kind == PacketKind::Read) {
      robot_.read(request.t, sample_);
      robot_.record(state_, 0);
      reply.kind = PacketKind::Sample;
      pack_row(sample_.q, reply.rows[0]);
      pack_row(sample_.theta, reply.rows[1]);
      pack_row(state_.q.row(0), reply.rows[2]);
      pack_row(state_.qd.row(0), reply.rows[3]);
      pack_row(state_.theta.row(0), reply.rows[4]);
      reply.link_arrived = bits(sample_.link_arrived);
      reply.motor_arrived = bits(sample_.motor_arrived);
      return true;
    }
    if (request.kind == PacketKind::Write) {
      for (int j = 0; j < n_; ++j) command_.tau[j] = request.rows[0][j];
      unpack_bits(request.brake, command_.brake);
      last_t_ = request.t;
      period_ = request.period;
      reply.kind = PacketKind::WriteReply;
      reply.status = static_cast<std::uint16_t>(robot_.write(request.t, request.period, command_));
      return true;
    }
    return false;
  }

  // The loop went silent mid-run: zero torque and every brake, once.
  void brake() {
    if (!running_) return;
    command_.tau.setZero();
    command_.brake.setConstant(true);
    robot_.write(last_t_ + period_, period_, command_);
    running_ = false;
  }

 private:
  Hardware& robot_;
  int n_;
  EncoderSample sample_;
  HardwareCommand command_;
  LoopLog state_;  // one row: the robot's state as its record() gives it
  VectorJ q_start_, q_, theta_;
  double last_t_ = 0.0, period_ = 0.0;
  bool running_ = false;
};

}  // namespace

std::int64_t serve_robot(Hardware& robot, Transport& transport, double watchdog,
                         const std::function<bool()>& keep_going) {
  require(watchdog > 0.0, "serve.watchdog", "must be > 0 s (inf: never)", watchdog);
  Server server(robot);
  PacketBytes bytes{};
  Packet request, reply;
  std::int64_t answered = 0;
  double silent = 0.0;
  while (keep_going()) {
    const std::size_t size = transport.receive(bytes, kServePoll);
    if (size == 0) {
      silent += kServePoll;
      if (silent >= watchdog) server.brake();
      continue;
    }
    silent = 0.0;
    if (read_packet(bytes.data(), size, request) != PacketError::None || !server.answer(request, reply)) continue;
    write_packet(reply, bytes);
    transport.send(bytes);
    ++answered;
  }
  return answered;
}

}  // namespace psofnn::io
