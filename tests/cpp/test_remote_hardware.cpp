// A robot in another process: the packets' reader and writer, the UDP and shared-memory links, and
// a loop around a RemoteHardware that a serve_robot() of the same simulated world answers, which
// runs as the loop around its own world, bit for bit. A robot that stops answering, answers late
// or corrupt, or has another dof, and endpoints that cannot be opened.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/control/simulated_world.hpp"
#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/remote_hardware.hpp"
#include "support.hpp"

namespace psofnn::io {
namespace {

using psofnn::testing::config;

Packet filled_packet() {
  Packet p;
  p.kind = PacketKind::Sample;
  p.sequence = 4'000'000'001u;
  p.dof = 7;
  p.status = 1;
  p.t = 1.25;
  p.period = 1e-3;
  for (int r = 0; r < kPacketRows; ++r) {
    for (int j = 0; j < 7; ++j) p.rows[r][j] = std::ldexp(1.0 + r + 0.1 * j, -j) * (j % 2 ? -1 : 1);
  }
  p.rows[1][3] = std::numeric_limits<double>::quiet_NaN();
  p.link_arrived = 0b1011011;
  p.motor_arrived = 0b0101;
  p.brake = 0b1000001;
  return p;
}

TEST(HardwarePacket, EveryFieldReadsBackAndACorruptPacketIsRefused) {
  const Packet p = filled_packet();
  PacketBytes bytes{};
  write_packet(p, bytes);
  EXPECT_EQ(bytes.size(), 528u);
  Packet q;
  ASSERT_EQ(read_packet(bytes.data(), bytes.size(), q), PacketError::None);
  EXPECT_EQ(q.kind, p.kind);
  EXPECT_EQ(q.sequence, p.sequence);
  EXPECT_EQ(q.dof, 7);
  EXPECT_EQ(q.status, 1);
  EXPECT_EQ(q.t, 1.25);
  EXPECT_EQ(q.period, 1e-3);
  for (int r = 0; r < kPacketRows; ++r) {
    for (int j = 0; j < kPacketJoints; ++j) {
      if (r == 1 && j == 3) continue;
      EXPECT_EQ(q.rows[r][j], j < 7 ? p.rows[r][j] : 0.0) << r << " " << j;
    }
  }
  EXPECT_TRUE(std::isnan(q.rows[1][3]));
  EXPECT_EQ(q.link_arrived, p.link_arrived);
  EXPECT_EQ(q.motor_arrived, p.motor_arrived);
  EXPECT_EQ(q.brake, p.brake);
  // Any flipped bit is caught by the checksum; a short datagram, another magic or version, a kind
  // or dof out of range are each named.
  for (const std::size_t at : {std::size_t{9}, std::size_t{100}, std::size_t{515}}) {
    PacketBytes flipped = bytes;
    flipped[at] ^= 0x10;
    EXPECT_EQ(read_packet(flipped.data(), flipped.size(), q), PacketError::Checksum) << at;
  }
  EXPECT_EQ(read_packet(bytes.data(), bytes.size() - 1, q), PacketError::Magic);
  PacketBytes other = bytes;
  other[0] ^= 1;
  EXPECT_EQ(read_packet(other.data(), other.size(), q), PacketError::Magic);
  other = bytes;
  other[4] = 2;
  EXPECT_EQ(read_packet(other.data(), other.size(), q), PacketError::Version);
  Packet odd = p;
  odd.kind = static_cast<PacketKind>(9);
  write_packet(odd, other);
  EXPECT_EQ(read_packet(other.data(), other.size(), q), PacketError::Kind);
  odd = p;
  odd.dof = kPacketJoints + 1;
  write_packet(odd, other);
  EXPECT_EQ(read_packet(other.data(), other.size(), q), PacketError::Dof);
  EXPECT_STREQ(packet_error_name(PacketError::Checksum), "checksum mismatch");
}

// 10^5 seeded damaged packets: random bytes, truncations and single flipped bits (anywhere, the
// checksum and padding included) are each refused.
TEST(HardwarePacket, RandomTruncatedAndFlippedBytesAreNeverTakenForAPacket) {
  PacketBytes valid{};
  write_packet(filled_packet(), valid);
  std::mt19937_64 rng(20261225);
  Packet out;
  int taken = 0;
  for (int i = 0; i < 100'000; ++i) {
    PacketBytes bytes = valid;
    std::size_t size = bytes.size();
    if (i % 3 == 0) {
      for (unsigned char& c : bytes) c = static_cast<unsigned char>(rng());
    } else if (i % 3 == 1) {
      size = rng() % bytes.size();
    } else {
      bytes[rng() % bytes.size()] ^= static_cast<unsigned char>(1u << (rng() % 8));
    }
    if (read_packet(bytes.data(), size, out) == PacketError::None) ++taken;
  }
  EXPECT_EQ(taken, 0);
}

std::string shm_endpoint(const std::string& tag) { return "shm:test-" + tag + "-" + std::to_string(getpid()); }

// serve_robot() of a config's simulated world on a thread, at `endpoint` (udp port 0: any).
class Served {
 public:
  Served(const LoopConfig& c, const std::string& endpoint, double watchdog = INFINITY)
      : world_(*c.robot, c.options.plant, c.options.sensors, c.options.faults, c.options.disturbances),
        transport_(open_transport(endpoint, TransportRole::Robot)),
        thread_([this, watchdog] { answered = serve_robot(world_, *transport_, watchdog, [this] { return !stop_; }); }) {}
  ~Served() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::string endpoint() const { return transport_->endpoint(); }
  SimulatedWorld& world() { return world_; }
  std::int64_t answered = 0;

 private:
  SimulatedWorld world_;
  std::unique_ptr<Transport> transport_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::unique_ptr<ControlLoop> remote_loop(const LoopConfig& c, const std::string& endpoint, double timeout = 2.0,
                                         RemoteHardware** robot = nullptr) {
  auto hardware = std::make_unique<RemoteHardware>(*c.robot, open_transport(endpoint, TransportRole::Loop), timeout);
  if (robot != nullptr) *robot = hardware.get();
  return std::make_unique<ControlLoop>(*c.robot, *c.reference, *c.controller, c.options, std::move(hardware));
}

TEST(RemoteHardware, ALoopAroundARobotInAnotherThreadRunsAsAroundItsOwnWorldBitForBit) {
  for (const char* name : {"paper3_fnn.yaml", "arm7_flex_pid.yaml"}) {
    // Both encoders of joint 1 fail at 0.8 s: missing flags and NaN cross the link, brakes come back.
    const LoopConfig c = config(name, "faults: [{type: sensor_nan, encoder: link, joint: 1, start: 0.8}, "
                                      "{type: sensor_missing, encoder: motor, joint: 1, start: 0.8}]");
    auto own = c.make_loop();
    own->run(c.options.steps);
    ASSERT_NE(own->log().first_fault, FaultCode::None);
    for (const std::string at : {std::string("udp:127.0.0.1:0"), shm_endpoint("same")}) {
      SCOPED_TRACE(std::string(name) + " over " + at);
      Served robot(c, at);
      RemoteHardware* remote = nullptr;
      auto loop = remote_loop(c, robot.endpoint(), 2.0, &remote);
      loop->run(c.options.steps);
      EXPECT_TRUE(testing::same_log(own->log(), loop->log()));
      EXPECT_TRUE(loop->command().brake[1]);
      const LinkCounts& counts = remote->counts();
      EXPECT_EQ(counts.requests, 1 + 2 * c.options.steps);  // the reset, then a read and a write per cycle
      EXPECT_EQ(counts.lost + counts.late + counts.corrupt, 0);
      // reset() runs the same again.
      loop->reset();
      loop->run(c.options.steps);
      EXPECT_TRUE(testing::same_log(own->log(), loop->log()));
    }
  }
}

TEST(RemoteHardware, StepAllocatesNothing) {
  const LoopConfig c = config("paper3_fnn.yaml", testing::sensor_fault("sensor_nan", "link", 2, 0.5));
  for (const std::string at : {std::string("udp:127.0.0.1:0"), shm_endpoint("alloc")}) {
    Served robot(c, at);
    auto loop = remote_loop(c, robot.endpoint());
    loop->step();
    testing::AllocationCounter counter;  // the robot's thread included
    for (int k = 1; k < c.options.steps; ++k) loop->step();
    EXPECT_EQ(counter.count(), 0u) << at;
  }
}

TEST(RemoteHardware, ARobotThatStopsAnsweringFaultsTheLoopAndHaltsIt) {
  const LoopConfig c = config("paper3_pid.yaml");
  for (const std::string at : {std::string("udp:127.0.0.1:0"), shm_endpoint("stops")}) {
    SCOPED_TRACE(at);
    Served robot(c, at);
    RemoteHardware* remote = nullptr;
    auto loop = remote_loop(c, robot.endpoint(), 0.05, &remote);
    EXPECT_EQ(loop->run(500), 500);
    robot.stop();
    // The read finds no sample (sensor_missing: the safe state), the write is not confirmed: halted.
    EXPECT_EQ(loop->step(), LoopStatus::Halted);
    EXPECT_EQ(loop->log().first_fault, FaultCode::SensorMissing);
    EXPECT_EQ(loop->log().fault_cycle, 500);
    EXPECT_TRUE(loop->log().faults[500] & static_cast<std::int32_t>(FaultCode::HardwareLost));
    EXPECT_TRUE(loop->halted());
    EXPECT_EQ(remote->counts().lost, 2);
    EXPECT_EQ(loop->step(), LoopStatus::Halted);  // nothing is sent any more
    EXPECT_EQ(remote->counts().requests, 1 + 2 * 501);
  }
}

// A robot that loses its loop brakes: zero torque, every brake engaged.
class Watched final : public Hardware {
 public:
  explicit Watched(const LoopConfig& c)
      : world_(*c.robot, c.options.plant, c.options.sensors, c.options.faults, c.options.disturbances) {}
  int dof() const override { return world_.dof(); }
  void reset(const VectorJ& q_start, VectorJ& q, VectorJ& theta) override { world_.reset(q_start, q, theta); }
  void read(double t, EncoderSample& sample) noexcept override { world_.read(t, sample); }
  HardwareStatus write(double t, double period, const HardwareCommand& command) noexcept override {
    ++writes;
    braked = command.brake.all() && command.tau.norm() == 0.0;
    return world_.write(t, period, command);
  }
  void record(LoopLog& log, int k) noexcept override { world_.record(log, k); }
  std::atomic<int> writes{0};
  std::atomic<bool> braked{false};

 private:
  SimulatedWorld world_;
};

TEST(RemoteHardware, ARobotWhoseLoopGoesSilentIsBraked) {
  const LoopConfig c = config("paper3_pid.yaml");
  Watched watched(c);
  auto transport = open_transport("udp:127.0.0.1:0", TransportRole::Robot);
  std::atomic<bool> stop{false};
  std::thread server([&] { serve_robot(watched, *transport, 0.3, [&] { return !stop; }); });
  {
    auto loop = remote_loop(c, transport->endpoint());
    loop->run(200);
  }
  EXPECT_EQ(watched.writes, 200);
  EXPECT_FALSE(watched.braked);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_EQ(watched.writes, 201);  // once
  EXPECT_TRUE(watched.braked);
  stop = true;
  server.join();
  testing::expect_invalid([&] { serve_robot(watched, *transport, 0.0, [] { return false; }); },
                          "serve.watchdog: must be > 0 s (inf: never), got 0");
}

// A robot by hand: before each real reply it sends a corrupt packet and a reply to an older request.
TEST(RemoteHardware, CorruptAndLateRepliesArePassedOver) {
  const LoopConfig c = config("paper3_pid.yaml");
  SimulatedWorld world(*c.robot, c.options.plant, c.options.sensors, c.options.faults, c.options.disturbances);
  auto transport = open_transport("udp:127.0.0.1:0", TransportRole::Robot);
  std::atomic<bool> stop{false};
  std::thread robot([&] {
    PacketBytes bytes{};
    Packet request, reply;
    while (!stop) {
      const std::size_t size = transport->receive(bytes, 0.05);
      if (size == 0 || read_packet(bytes.data(), size, request) != PacketError::None) continue;
      reply = Packet();
      reply.dof = request.dof;
      reply.sequence = request.sequence;
      if (request.kind == PacketKind::Reset) {
        reply.kind = PacketKind::ResetReply;
        VectorJ q(3), theta(3), start(3);
        for (int j = 0; j < 3; ++j) start[j] = request.rows[0][j];
        world.reset(start, q, theta);
        for (int j = 0; j < 3; ++j) reply.rows[0][j] = q[j], reply.rows[1][j] = theta[j];
      } else {
        reply.kind = request.kind == PacketKind::Read ? PacketKind::Sample : PacketKind::WriteReply;
        reply.link_arrived = reply.motor_arrived = 0b111;
        for (int j = 0; j < 3; ++j) reply.rows[0][j] = reply.rows[1][j] = reply.rows[2][j] = 0.5;
        Packet stale = reply;
        stale.sequence -= 1;
        write_packet(stale, bytes);
        bytes[200] ^= 1;
        transport->send(bytes);  // corrupt
        bytes[200] ^= 1;
        transport->send(bytes);  // late
      }
      write_packet(reply, bytes);
      transport->send(bytes);
    }
  });
  RemoteHardware* remote = nullptr;
  auto loop = remote_loop(c, transport->endpoint(), 1.0, &remote);
  loop->run(10);
  stop = true;
  robot.join();
  EXPECT_EQ(remote->counts().corrupt, 20);
  EXPECT_EQ(remote->counts().late, 20);
  EXPECT_EQ(remote->counts().lost, 0);
  EXPECT_EQ(loop->log().q(9, 2), 0.5);
}

TEST(RemoteHardware, NoRobotOrAnotherDofIsAClearError) {
  const LoopConfig c = config("paper3_pid.yaml");
  auto nobody = open_transport("udp:127.0.0.1:0", TransportRole::Robot);  // bound, never answers
  const std::string silent = nobody->endpoint();
  try {
    remote_loop(c, silent, 0.1);
    FAIL() << "no error";
  } catch (const FailureError& e) {
    EXPECT_EQ(std::string(e.what()), "hardware: the robot at " + silent + " did not answer a reset within the timeout (0.1 s)");
  }
  const LoopConfig arm7 = config("arm7_flex_pid.yaml");
  Served seven(arm7, shm_endpoint("dof"));
  try {
    remote_loop(c, seven.endpoint());
    FAIL() << "no error";
  } catch (const FailureError& e) {
    EXPECT_EQ(std::string(e.what()), "hardware: the robot at " + seven.endpoint() + " has 7 joints, the model 3");
  }
  testing::expect_invalid([&] { RemoteHardware(*c.robot, open_transport(silent, TransportRole::Loop), 0.0); },
                          "hardware.timeout: must be finite and > 0 s, got 0");
}

TEST(Transport, BadEndpointsAreNamed) {
  for (const auto& [endpoint, role, error] : std::vector<std::tuple<std::string, TransportRole, std::string>>{
           {"tcp:127.0.0.1:5000", TransportRole::Loop, "must be udp:HOST:PORT or shm:NAME, got 'tcp:127.0.0.1:5000'"},
           {"udp:127.0.0.1", TransportRole::Loop, "udp:HOST:PORT needs a host and a port in 1..65535"},
           {"udp:127.0.0.1:0", TransportRole::Loop, "a robot may bind port 0"},
           {"udp:127.0.0.1:70000", TransportRole::Robot, "got 'udp:127.0.0.1:70000'"},
           {"udp::5000", TransportRole::Loop, "needs a host"},
           {"udp:0.0.0.0:0", TransportRole::Robot, "a robot listens on loopback only (127.0.0.0/8)"},
           {"shm:a/b", TransportRole::Robot, "shm:NAME needs a name of letters, digits"},
           {"shm:", TransportRole::Robot, "shm:NAME needs a name"},
           {"shm:nobody-" + std::to_string(getpid()), TransportRole::Loop, "no robot serves /dev/shm/psofnn-nobody-"}}) {
    testing::expect_invalid([&] { open_transport(endpoint, role, "--hardware"); }, "--hardware: ");
    testing::expect_invalid([&] { open_transport(endpoint, role, "--hardware"); }, error);
  }
  testing::expect_invalid([] { open_transport("shm:x", TransportRole::Robot, "--serve", -1.0); },
                          "--serve.spin: must be in [0, 1] s, got -1");
  // A region in use is not taken over; it is removed with its robot.
  const std::string name = shm_endpoint("twice");
  {
    auto first = open_transport(name, TransportRole::Robot);
    testing::expect_invalid([&] { open_transport(name, TransportRole::Robot); }, "exists (another robot, or a stale one");
  }
  EXPECT_NO_THROW(open_transport(name, TransportRole::Robot));
}

}  // namespace
}  // namespace psofnn::io
