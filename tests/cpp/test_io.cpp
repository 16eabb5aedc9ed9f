// The io layer: one number reader and writer, the file reader's refusals, Key errors, and the
// hostile inputs every reader must reject with a message naming the key.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <functional>
#include <random>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/io/fnn_file.hpp"
#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/plan_file.hpp"
#include "psofnn/io/robot_file.hpp"
#include "psofnn/io/yaml.hpp"
#include "psofnn/trajectory/reference_spec.hpp"
#include "robots.hpp"
#include "support.hpp"

using namespace psofnn;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "no error";
}

#define EXPECT_ERROR(call, fragment)                                   \
  do {                                                                 \
    const std::string message = error_of([&] { (void)(call); });       \
    EXPECT_NE(message.find(fragment), std::string::npos) << message;   \
  } while (0)

std::string paper3_text() { return io::read_file(psofnn::testing::preset_path("paper3"), "robot file"); }

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

}  // namespace

TEST(Io, NumbersRoundTripInOneSpelling) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<std::uint64_t> bits;
  for (int i = 0; i < 20000; ++i) {
    std::uint64_t b = bits(rng);
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (std::isnan(v)) continue;
    const std::optional<double> back = parse_number(format_number(v));
    ASSERT_TRUE(back) << format_number(v);
    EXPECT_EQ(std::memcmp(&*back, &v, sizeof v), 0) << format_number(v);
  }
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(INFINITY), ".inf");
  EXPECT_EQ(format_number(-INFINITY), "-.inf");
  EXPECT_EQ(format_number(NAN), ".nan");
  for (const char* inf : {".inf", "inf", "+inf", "Infinity", ".Inf", "INF", "+.inf"}) EXPECT_EQ(*parse_number(inf), INFINITY) << inf;
  for (const char* inf : {"-.inf", "-inf", "-Infinity"}) EXPECT_EQ(*parse_number(inf), -INFINITY) << inf;
  for (const char* nan : {".nan", "nan", "NaN", ".NaN"}) EXPECT_TRUE(std::isnan(*parse_number(nan))) << nan;
  EXPECT_EQ(*parse_number("+2.5E+2"), 250.0);
  EXPECT_EQ(*parse_number("1e999"), INFINITY);
  EXPECT_EQ(*parse_number("-1e-999"), -0.0);
  for (const char* bad : {"", "-", "0x10", "1,5", "1e", "nan(1)", "infinite", " 1", "1 ", "--1", "1_000", "true"}) {
    EXPECT_FALSE(parse_number(bad)) << bad;
  }
}

TEST(Io, TheSameSpellingsInEveryReader) {
  // `Infinity` was accepted in a robot file and rejected as plant.velocity_limit.
  const RobotModel robot = io::parse_robot(replaced(paper3_text(), "qd_max: 3.0", "qd_max: Infinity"));
  EXPECT_TRUE(std::isinf(robot.links()[0].limits.qd_max));
  const LoopOptions o =
      io::read_loop_options(io::Key(io::parse_yaml("plant: {velocity_limit: Infinity}", "t"), ""), 3);
  EXPECT_TRUE(std::isinf(o.plant.velocity_limit));
}

TEST(Io, FileReaderAcceptsOnlyBoundedRegularFiles) {
  const std::string dir = ::testing::TempDir() + "psofnn_io_files";
  std::filesystem::create_directories(dir);
  const std::string fifo = dir + "/robot.fifo";
  std::remove(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_ERROR(io::read_file(fifo, "robot file"), "is not a regular file (a FIFO)");
  EXPECT_ERROR(io::read_file("/dev/zero", "robot file"), "is not a regular file (a character device)");
  EXPECT_ERROR(io::read_file("/dev/urandom", "robot file"), "a character device");
  EXPECT_ERROR(io::read_file(dir, "robot file"), "(a directory)");
  EXPECT_ERROR(io::read_file(psofnn::testing::preset_path("paper3") + std::string("\0.x", 3), "robot file"), "NUL byte");
  EXPECT_ERROR(io::read_file(dir + "/missing.yaml", "robot file"), "cannot be opened (No such file or directory)");
  const std::string big = dir + "/big.yaml";
  {
    std::ofstream out(big);
    out << "# " << std::string(io::kMaxFileBytes, 'x') << "\n";
  }
  EXPECT_ERROR(io::read_file(big, "robot file"), "larger than the limit of 64 MiB");
  std::filesystem::remove_all(dir);
  // Every file reader goes through it.
  EXPECT_ERROR(io::load_robot("/dev/zero"), "robot file '/dev/zero': is not a regular file");
  EXPECT_ERROR(io::load_urdf("/dev/zero", "a", "b"), "URDF file '/dev/zero'");
  EXPECT_ERROR(io::load_loop_config("/dev/zero"), "loop config '/dev/zero'");
}

TEST(Io, KeyErrorsNameThePathForEveryTypeMismatch) {
  const std::string text = paper3_text();
  EXPECT_ERROR(io::parse_robot(replaced(text, "name: paper3", "name: [a, b]")), "name: must be a scalar, got a list");
  EXPECT_ERROR(io::parse_robot(replaced(text, "convention: standard", "convention: {x: 1}")),
               "convention: must be a scalar, got a mapping");
  EXPECT_ERROR(io::parse_robot("links: 3"), "links: must be a list, got '3'");
  EXPECT_ERROR(io::parse_robot("- 1\n- 2"), "<top level>: must be a mapping, got a list");
  EXPECT_ERROR(io::parse_robot("links:\n  - 7"), "links[0]: must be a mapping, got '7'");
  EXPECT_ERROR(io::parse_robot("? [a]\n: 1"), "keys must be plain names");
  EXPECT_ERROR(io::parse_loop_config("robot: paper3\nplant: 3\n", ".", {psofnn::testing::preset_dir()}),
               "plant: must be a mapping, got '3'");
  EXPECT_ERROR(io::parse_loop_config("robot: [paper3]\n", ".", {psofnn::testing::preset_dir()}),
               "robot: must be a scalar, got a list");
  EXPECT_ERROR(io::parse_loop_config("robot: paper3\ncontroller: {type: [pid]}\n", ".", {psofnn::testing::preset_dir()}),
               "controller.type: must be a scalar, got a list");
}

TEST(Io, DuplicateKeysAreRejectedInEveryMap) {
  const std::string text = paper3_text();
  EXPECT_ERROR(io::parse_robot(replaced(text, "mass: 0.46", "mass: 0.46\n    mass: 0.5")), "links[0].mass: duplicate key");
  EXPECT_ERROR(io::parse_robot("name: a\nname: b\nlinks: []"), "name: duplicate key");
  const std::string config = io::read_file(psofnn::testing::data_path("control/paper3_fnn.yaml"), "loop config");
  EXPECT_ERROR(io::parse_loop_config(replaced(config, "controller:", "controller:\n  kp: 1"), psofnn::testing::data_path("control")),
               "controller.kp: duplicate key");
  EXPECT_ERROR(io::parse_loop_config("robot: {name: a, name: b}\n"), "robot.name: duplicate key");
  EXPECT_ERROR(io::parse_fnn("inputs: 1\ninputs: 1\n"), "network.inputs: duplicate key");
}

TEST(Io, InlineRobotErrorsNameTheFullPath) {
  EXPECT_ERROR(io::parse_loop_config("robot: {links: [{a: 1}]}\n"), "robot.links[0].alpha: missing required key");
}

TEST(Io, JointLimitsAtTheWrongInfinityAreRejected) {
  const std::string text = paper3_text();
  EXPECT_ERROR(io::parse_robot(replaced(text, "q_min: -3.1\n    q_max: 3.1", "q_min: .inf\n    q_max: .inf")),
               "links[0] (link1).q_min: must be finite, got inf");
  EXPECT_ERROR(io::parse_robot(replaced(text, "q_min: -3.1\n    q_max: 3.1", "q_min: -.inf\n    q_max: -.inf")),
               "links[0] (link1).q_max: must be finite, got -inf");
  const RobotModel open = io::parse_robot(replaced(text, "q_min: -3.1\n    q_max: 3.1", "q_min: -.inf\n    q_max: .inf"));
  EXPECT_TRUE(std::isinf(open.links()[0].limits.q_max));
}

TEST(Io, AbsurdMagnitudesAreRejectedNamingTheKey) {
  const std::string text = paper3_text();
  EXPECT_ERROR(io::parse_robot(replaced(text, "d: 0.14", "d: 1e308")), "links[0].d: magnitude must be at most 1000 m, got 1e+308");
  EXPECT_ERROR(io::parse_robot(replaced(text, "mass: 0.46", "mass: 1e300")), "links[0] (link1).mass: magnitude must be at most");
  EXPECT_ERROR(io::parse_robot(replaced(text, "com: [0.0, -0.07, 0.0]", "com: [0.0, -1e200, 0.0]")), "links[0] (link1).com[1]");
  EXPECT_ERROR(io::parse_robot(replaced(text, "stiffness: 40.0", "stiffness: 1e20")), "links[0] (link1).stiffness");
  EXPECT_ERROR(io::parse_robot(replaced(text, "[0.0, 0.0, -9.81]", "[0.0, 0.0, -1e9]")), "gravity[2]: magnitude must be at most 1000");
}

// The sensors' measurement delay: read, written only when set, and refused out of its bounds.
TEST(Io, LoopConfigSensorDelayRoundTripsAndNamesBadValues) {
  const std::string pid = io::read_file(psofnn::testing::data_path("control/paper3_pid.yaml"), "loop config");
  const std::string dir = psofnn::testing::data_path("control");
  const auto with_delay = [&](const std::string& value) {
    return replaced(pid, "seed: 1}", "seed: 1, delay_cycles: " + value + "}");
  };
  const io::LoopConfig c = io::parse_loop_config(with_delay("3"), dir);
  EXPECT_EQ(c.options.sensors.delay_cycles, 3);
  YAML::Node root(YAML::NodeType::Map);
  io::write_loop_options(root, c.options, true);
  root["plant"].remove("flexible");
  EXPECT_EQ(io::read_loop_options(io::Key(root, ""), 3).sensors.delay_cycles, 3);
  YAML::Node undelayed(YAML::NodeType::Map);
  io::write_loop_options(undelayed, LoopOptions(), true);
  EXPECT_FALSE(undelayed["sensors"]["delay_cycles"]);  // files of undelayed loops stay as they were
  EXPECT_EQ(io::parse_loop_config(pid, dir).options.sensors.delay_cycles, 0);
  EXPECT_EQ(error_of([&] { io::parse_loop_config(with_delay("101"), dir); }),
            "sensors.delay_cycles: must be in [0, 100] cycles, got 101");
  EXPECT_EQ(error_of([&] { io::parse_loop_config(with_delay("-1"), dir); }),
            "sensors.delay_cycles: must be in [0, 100] cycles, got -1");
  EXPECT_ERROR(io::parse_loop_config(with_delay("1.5"), dir), "sensors.delay_cycles: ");
  EXPECT_ERROR(io::parse_loop_config(with_delay("two"), dir), "sensors.delay_cycles: ");
}

// hold_start is unset or a finite number: NaN is refused, never read as "unset", and an unset
// hold_start is written as no key.
TEST(Io, HoldStartIsUnsetOrFinite) {
  const std::string pid = io::read_file(psofnn::testing::data_path("control/paper3_pid.yaml"), "loop config");
  const std::string dir = psofnn::testing::data_path("control");
  EXPECT_FALSE(io::parse_loop_config(pid, dir).options.hold_start.has_value());
  EXPECT_EQ(io::parse_loop_config(pid + "hold_start: 1.25\n", dir).options.hold_start, 1.25);
  EXPECT_EQ(error_of([&] { io::parse_loop_config(pid + "hold_start: .nan\n", dir); }),
            "hold_start: must be finite, got nan");
  EXPECT_ERROR(io::parse_loop_config(pid + "hold_start: .inf\n", dir), "hold_start: must be finite");
  LoopOptions nan;
  nan.hold_start = std::nan("");
  EXPECT_ERROR(nan.validate(3), "hold_start: must be finite");
  YAML::Node root(YAML::NodeType::Map);
  io::write_loop_options(root, LoopOptions(), true);
  EXPECT_FALSE(root["hold_start"]);
}

// Loading a plan re-simulates it; keep_going stops that within a cycle (Ctrl-C in Plan.load).
TEST(Io, LoadPlanStopsWhenKeepGoingSaysSo) {
  const std::string plan = psofnn::testing::data_path("plans/pso_nn_30x60_k4.yaml");
  int asked = 0;
  EXPECT_THROW(io::load_plan(plan, {}, [&] { return ++asked < 100; }), InterruptedError);
  EXPECT_EQ(asked, 100);
  EXPECT_GT(io::load_plan(plan).loop_options.steps, 100);
}

// Shapers nest at most kMaxShapingDepth deep, in the API and in every file.
TEST(Io, ShapedReferencesNestBoundedly) {
  std::string nested = "{type: quintic, q0: [0, 0, 0], qf: [0.1, 0.1, 0.1], duration: 1}";
  for (int depth = 1; depth <= kMaxShapingDepth + 1; ++depth) {
    nested = "{type: shaped, frequency_hz: 5, base: " + nested + "}";
    const std::string text = "robot: " + psofnn::testing::preset_path("paper3") +
                             "\ncontroller: {type: pid, kp: 40, kd: 1}\nreference: " + nested + "\n";
    if (depth <= kMaxShapingDepth) {
      EXPECT_EQ(static_cast<const ShapedTrajectory&>(*io::parse_loop_config(text).reference).depth(), depth);
    } else {
      EXPECT_EQ(error_of([&] { io::parse_loop_config(text); }),
                "reference: ShapedTrajectory: shapers: must nest at most 4 deep (each triples a cycle's reference "
                "samples), got 5");
    }
  }
}

// Presets: first the caller's folders, then $PSOFNN_DATA_DIR when set and not empty, then the installed ones.
TEST(Io, PresetSearchPathPutsTheEnvironmentBetween) {
  unsetenv("PSOFNN_DATA_DIR");
  EXPECT_EQ(io::preset_search_path({"first"}, {"installed"}), (std::vector<std::string>{"first", "installed"}));
  setenv("PSOFNN_DATA_DIR", "env", 1);
  EXPECT_EQ(io::preset_search_path({"first"}, {"installed"}), (std::vector<std::string>{"first", "env", "installed"}));
  setenv("PSOFNN_DATA_DIR", "", 1);
  EXPECT_EQ(io::preset_search_path({}, {"installed"}), (std::vector<std::string>{"installed"}));
  unsetenv("PSOFNN_DATA_DIR");
}

TEST(Io, NetworkFileSizesAreBounded) {
  EXPECT_ERROR(io::parse_fnn("inputs: 100000\nrules: 1\noutputs: 1\n"), "network.inputs: must be in [1, 1000]");
  EXPECT_ERROR(io::parse_fnn("inputs: 1000\nrules: 10000\noutputs: 1000\n"), "more than the limit of 10000000");
  EXPECT_ERROR(io::parse_fnn("inputs: 0\nrules: 1\noutputs: 1\n"), "network.inputs: must be in [1, 1000], got 0");
}

TEST(Io, NestingDepthIsBounded) {
  std::string deep;
  for (int i = 0; i < 40000; ++i) deep += "[";
  EXPECT_ERROR(io::parse_robot(deep), "invalid YAML");
}

TEST(Io, MessagesAreValidUtf8) {
  EXPECT_EQ(io::printable("abc"), "abc");
  EXPECT_EQ(io::printable("\xff\xfe"), "\\xff\\xfe");
  EXPECT_EQ(io::printable("caf\xc3\xa9"), "caf\xc3\xa9");
  EXPECT_EQ(io::printable("a\nb"), "a\\x0ab");
  EXPECT_EQ(io::printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_ERROR(io::parse_robot(replaced(paper3_text(), "type: revolute", "type: rev\xff")),
               "must be one of revolute, prismatic, got 'rev\\xff'");
}

TEST(Io, RobotFileRoundTripsExactly) {
  const RobotModel a = psofnn::testing::arm7();
  const RobotModel b = io::parse_robot(io::robot_to_yaml(a));
  EXPECT_EQ(io::robot_to_yaml(a), io::robot_to_yaml(b));
  Dynamics da(a), db(b);
  const VectorJ q = VectorJ::Constant(a.dof(), 0.3);
  EXPECT_EQ(da.mass_matrix(q), db.mass_matrix(q));
}

// ---- references ------------------------------------------------------------------------------

namespace {

// write_reference as text, read back on `model`.
std::unique_ptr<Trajectory> written_and_read(const Trajectory& reference, const RobotModel& model) {
  const std::string text = io::emit_yaml(io::write_reference(reference, model));
  return io::read_reference(io::Key(io::parse_yaml(text, "reference"), "reference"), model);
}

// Whether two references give the same samples, bit for bit, before, during and after the move.
bool same_samples(const Trajectory& a, const Trajectory& b) {
  TrajectorySample sa, sb;
  for (int k = -10; k <= 1010; ++k) {
    const double t = a.duration() * k / 1000.0;
    a.sample(t, sa);
    b.sample(t, sb);
    if (sa.q != sb.q || sa.qd != sb.qd || sa.qdd != sb.qdd || sa.jerk != sb.jerk || sa.snap != sb.snap) return false;
  }
  return true;
}

// The model's speed, acceleration and jerk limits, which an S-curve defaults to.
std::array<VectorJ, 3> scurve_limits(const RobotModel& model) {
  return {model.limit(&JointLimits::qd_max), model.limit(&JointLimits::qdd_max), model.limit(&JointLimits::jerk_max)};
}

}  // namespace

TEST(Io, ReferenceWriterRoundTripsEveryTypeBitForBit) {
  const RobotModel model = psofnn::testing::paper3();
  std::mt19937_64 rng(11);
  const Eigen::VectorXd q0 = psofnn::testing::uniform_vector(rng, 3, -1.0, 1.0);
  const Eigen::VectorXd qf = psofnn::testing::uniform_vector(rng, 3, -1.0, 1.0);
  const double duration = std::uniform_real_distribution<double>(1.0, 2.0)(rng);
  const Eigen::MatrixXd interior = BSplineTrajectory::quintic_interior(q0, qf, 3) +
                                   Eigen::MatrixXd(psofnn::testing::uniform_vector(rng, 9, -0.1, 0.1).reshaped(3, 3));
  auto [v, a, j] = scurve_limits(model);
  const QuinticTrajectory quintic(q0, qf, duration);
  const BSplineTrajectory bspline(q0, qf, duration, interior);
  const SCurveTrajectory fastest(q0, qf, v, a, j);
  const SCurveTrajectory own_limits(q0, qf, 0.7 * v, a, j / 3.0);
  const std::vector<std::shared_ptr<const Trajectory>> references = {
      std::make_shared<QuinticTrajectory>(quintic),
      std::make_shared<BSplineTrajectory>(bspline),
      std::make_shared<BSplineTrajectory>(q0, qf, duration, Eigen::MatrixXd(0, 3)),
      std::make_shared<SCurveTrajectory>(fastest),
      std::make_shared<SCurveTrajectory>(q0, qf, 0.7 * v, a, j / 3.0, 1.3 * own_limits.minimum_duration()),
      std::make_shared<ShapedTrajectory>(quintic, 7.024656994789611, 0.011423998263247205),
      std::make_shared<ShapedTrajectory>(ShapedTrajectory(bspline, 3.3, 0.0), 9.1, 0.3)};
  for (const auto& reference : references) {
    const std::string text = io::emit_yaml(io::write_reference(*reference, model));
    const std::unique_ptr<Trajectory> back = written_and_read(*reference, model);
    EXPECT_EQ(back->spec().index(), reference->spec().index()) << text;
    EXPECT_EQ(back->duration(), reference->duration()) << text;
    EXPECT_TRUE(same_samples(*back, *reference)) << text;
    EXPECT_EQ(io::emit_yaml(io::write_reference(*back, model)), text);
  }
}

TEST(Io, ReferenceWriterLeavesOutTheModelsSCurveLimits) {
  const RobotModel model = psofnn::testing::paper3();
  const VectorJ q0 = psofnn::testing::vec({0.0, 0.3, -0.6}), qf = psofnn::testing::vec({1.0, 0.9, -1.2});
  auto [v, a, j] = scurve_limits(model);
  const SCurveTrajectory implicit(q0, qf, v, a, j, 1.5);
  EXPECT_EQ(io::emit_yaml(io::write_reference(implicit, model)),
            "type: scurve\nq0: [0, 0.3, -0.6]\nqf: [1, 0.9, -1.2]\nduration: 1.5\n");
  v[1] *= 0.5;
  const SCurveTrajectory slower(q0, qf, v, a, j, 1.5);
  EXPECT_EQ(io::emit_yaml(io::write_reference(slower, model)),
            "type: scurve\nq0: [0, 0.3, -0.6]\nqf: [1, 0.9, -1.2]\nduration: 1.5\nqd_max: " +
                io::emit_yaml(io::list_node(v)));
}

// ---- URDF -------------------------------------------------------------------------------------

namespace {

std::string urdf_link(const std::string& name, const std::string& mass, const std::string& inertia = "1e-3") {
  return "<link name=\"" + name + "\"><inertial><mass value=\"" + mass + "\"/><inertia ixx=\"" + inertia +
         "\" ixy=\"0\" ixz=\"0\" iyy=\"" + inertia + "\" iyz=\"0\" izz=\"" + inertia + "\"/></inertial></link>";
}

std::string urdf_joint(const std::string& name, const std::string& type, const std::string& parent,
                       const std::string& child) {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
         "\"/><origin xyz=\"0.1 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
}

std::string arm_with_tool(const std::string& tool_mass, const std::string& tool_inertia) {
  return "<robot name=\"r\"><link name=\"base\"/>" + urdf_link("a", "1") + urdf_link("tool", tool_mass, tool_inertia) +
         urdf_joint("ja", "revolute", "base", "a") + urdf_joint("jt", "fixed", "a", "tool") + "</robot>";
}

}  // namespace

TEST(IoUrdf, ACycleIsRejected) {
  const std::string xml = "<robot name=\"r\"><link name=\"base\"/>" + urdf_link("a", "1") + urdf_link("b", "1") +
                          urdf_link("c", "1") + urdf_joint("j0", "revolute", "base", "a") +
                          urdf_joint("j1", "revolute", "b", "c") + urdf_joint("j2", "revolute", "c", "b") + "</robot>";
  EXPECT_ERROR(io::parse_urdf(xml, "base", "c"), "the joints form a cycle through link");
  const std::string self = "<robot name=\"r\"><link name=\"base\"/>" + urdf_link("a", "1") +
                           urdf_joint("j0", "revolute", "base", "a") + urdf_joint("j1", "revolute", "a", "a") + "</robot>";
  EXPECT_ERROR(io::parse_urdf(self, "base", "a"), "link 'a' has two parents");
}

TEST(IoUrdf, ALinkWithTwoParentsIsRejected) {
  const std::string xml = "<robot name=\"r\"><link name=\"base\"/>" + urdf_link("a", "1") + urdf_link("b", "1") +
                          urdf_joint("j0", "revolute", "base", "a") + urdf_joint("j1", "revolute", "base", "b") +
                          urdf_joint("j2", "revolute", "a", "b") + "</robot>";
  EXPECT_ERROR(io::parse_urdf(xml, "base", "b"), "link 'b' has two parents (joints 'j1' and 'j2')");
}

TEST(IoUrdf, FixedLinkMassesAreCheckedNotDropped) {
  EXPECT_ERROR(io::parse_urdf(arm_with_tool("-0.5", "1e-3"), "base", "tool"), "link 'tool' <mass value>: must be finite and >= 0, got '-0.5'");
  EXPECT_ERROR(io::parse_urdf(arm_with_tool("nan", "1e-3"), "base", "tool"), "link 'tool' <mass value>: must be finite and >= 0, got 'nan'");
  EXPECT_ERROR(io::parse_urdf(arm_with_tool("0.5", "inf"), "base", "tool"), "link 'tool' <inertia ixx>: must be finite, got 'inf'");
  // Massless with rotational inertia (the Panda's flange): the inertia is kept, as KDL and Pinocchio do.
  const RobotModel with = io::parse_urdf(arm_with_tool("0", "0.1"), "base", "tool");
  const RobotModel without = io::parse_urdf(arm_with_tool("0", "0"), "base", "tool");
  Dynamics dw(with), dn(without);
  const VectorJ q = VectorJ::Zero(1);
  EXPECT_NEAR(dw.mass_matrix(q)(0, 0) - dn.mass_matrix(q)(0, 0), 0.1, 1e-12);
}

TEST(IoUrdf, DeepNestingIsRejectedBeforeParsing) {
  std::string xml = "<robot name=\"r\">";
  for (int i = 0; i < 40000; ++i) xml += "<a>";
  for (int i = 0; i < 40000; ++i) xml += "</a>";
  xml += "</robot>";
  EXPECT_ERROR(io::parse_urdf(xml, "base", "b"), "nested deeper than 64 levels");
  // Comments, declarations and quoted '>' do not count.
  const std::string ok = "<?xml version=\"1.0\"?><!-- <<<< --><robot name=\"r>\"><link name=\"base\"/>" +
                         urdf_link("a", "1") + urdf_joint("ja", "revolute", "base", "a") + "</robot>";
  EXPECT_EQ(io::parse_urdf(ok, "base", "a").dof(), 1);
}
