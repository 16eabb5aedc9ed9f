// URDF import against the equivalent modified-DH model (a URDF link frame is the Craig frame),
// fixed-joint merging, and every documented error.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <random>
#include <sstream>
#include <stdexcept>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/io/robot_file.hpp"
#include "psofnn/io/yaml.hpp"
#include "robots.hpp"
#include "support.hpp"

using namespace psofnn;

namespace {

std::string xyz(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out.precision(17);
  out << v.x() << " " << v.y() << " " << v.z();
  return out.str();
}

// Craig's Rx(alpha) Tx(a) Rz(theta) Tz(d) as a URDF joint origin (d along z commutes with Rz).
std::string origin(const DhRow& row) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(row.theta, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  const Eigen::Vector3d p = Eigen::Vector3d(row.a, 0, 0) + r * Eigen::Vector3d(0, 0, row.d);
  const Eigen::Vector3d ypr = r.eulerAngles(2, 1, 0);
  return "<origin xyz=\"" + xyz(p) + "\" rpy=\"" + xyz(Eigen::Vector3d(ypr(2), ypr(1), ypr(0))) + "\"/>";
}

std::string inertial(const LinkInertia& in) {
  std::ostringstream out;
  out.precision(17);
  const Eigen::Matrix3d& I = in.inertia;
  out << "<inertial><origin xyz=\"" << xyz(in.com) << "\" rpy=\"0 0 0\"/><mass value=\"" << in.mass << "\"/>"
      << "<inertia ixx=\"" << I(0, 0) << "\" ixy=\"" << I(0, 1) << "\" ixz=\"" << I(0, 2) << "\" iyy=\"" << I(1, 1)
      << "\" iyz=\"" << I(1, 2) << "\" izz=\"" << I(2, 2) << "\"/></inertial>";
  return out.str();
}

std::string to_urdf(const RobotModel& dh, double flange_mass, const Eigen::Vector3d& flange_offset) {
  std::ostringstream out;
  out << "<robot name=\"urdf_arm\"><link name=\"base\"/>";
  std::string parent = "base";
  for (int i = 0; i < dh.dof(); ++i) {
    const LinkSpec& l = dh.links()[i];
    const std::string name = "l" + std::to_string(i + 1);
    const bool revolute = l.dh.type == JointType::Revolute;
    out << "<link name=\"" << name << "\">" << inertial(l.inertia) << "</link>"
        << "<joint name=\"j" << i + 1 << "\" type=\"" << (revolute ? "revolute" : "prismatic") << "\">"
        << "<parent link=\"" << parent << "\"/><child link=\"" << name << "\"/>" << origin(l.dh)
        << "<axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"2\"/></joint>";
    parent = name;
  }
  out << "<link name=\"flange\"><inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"" << flange_mass
      << "\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>"
      << "<joint name=\"mount\" type=\"fixed\"><parent link=\"" << parent << "\"/><child link=\"flange\"/>"
      << "<origin xyz=\"" << xyz(flange_offset) << "\" rpy=\"0.3 0 0\"/></joint></robot>";
  return out.str();
}

const char* kTwoLinks = R"(<robot name="r"><link name="base"/>
<link name="a"><inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
<link name="b"/>
<joint name="ja" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="jb" type="JOINT_TYPE"><parent link="a"/><child link="b"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";

std::string two_links(const std::string& type) {
  std::string s = kTwoLinks;
  return s.replace(s.find("JOINT_TYPE"), 10, type);
}

// The two links with link b given a mass, so that b can end a chain.
std::string with_mass_on_b(std::string xml) {
  return xml.replace(xml.find("<link name=\"b\"/>"), 16,
                     "<link name=\"b\"><inertial><mass value=\"0.5\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" "
                     "iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial></link>");
}

void expect_error(const std::string& xml, const std::string& base, const std::string& tip, const std::string& fragment) {
  try {
    io::parse_urdf(xml, base, tip, "arm.urdf");
    FAIL() << "expected an error containing '" << fragment << "'";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Urdf, MatchesTheModifiedDhModel) {
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    const int dof = 3 + trial % 5;
    const Eigen::Vector3d offset(0.01 * trial, -0.02, 0.05);
    // The URDF's gravity is the default; build the DH twin with the same.
    const RobotModel random = psofnn::testing::random_chain(rng, dof, DhConvention::Modified);
    const RobotModel dh = RobotModel::from_dh("dh", DhConvention::Modified, random.links(), Eigen::Vector3d(0, 0, -9.81), offset)
                              .with_tool_payload(0.25);
    const RobotModel urdf = io::parse_urdf(to_urdf(random, 0.25, offset), "base", "flange");
    ASSERT_EQ(urdf.dof(), dof);
    EXPECT_LT((urdf.tool() - offset).norm(), 1e-15);
    EXPECT_DOUBLE_EQ(urdf.links()[0].limits.q_max, 3.0);
    EXPECT_DOUBLE_EQ(urdf.links()[0].limits.tau_max, 10.0);
    Dynamics du(urdf), dd(dh);
    Kinematics ku(urdf), kd(dh);
    for (int s = 0; s < 5; ++s) {
      const VectorJ q = psofnn::testing::random_vector(rng, dof, 1.5), qd = psofnn::testing::random_vector(rng, dof, 1.0);
      const VectorJ qdd = psofnn::testing::random_vector(rng, dof, 1.0);
      EXPECT_LT((du.inverse_dynamics(q, qd, qdd) - dd.inverse_dynamics(q, qd, qdd)).norm(), 1e-9 * (1 + dd.tau.norm()));
      EXPECT_LT((du.mass_matrix(q) - dd.mass_matrix(q)).norm(), 1e-9 * (1 + dd.mass.norm()));
      EXPECT_LT((ku.tool_pose(q).translation() - kd.tool_pose(q).translation()).norm(), 1e-12);
      EXPECT_LT((ku.compute_link_positions(q) - kd.compute_link_positions(q)).norm(), 1e-12);
    }
  }
}

TEST(Urdf, BranchesOffTheChainAreNamedWithTheirSubtrees) {
  // A gripper on link a (two fingers, one with a pad below it) and a camera on the fixed base.
  const std::string inertial =
      R"(<inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>)";
  std::string xml = with_mass_on_b(two_links("revolute"));
  const std::string extra =
      "<link name=\"left\">" + inertial + "</link><link name=\"right\">" + inertial + "</link><link name=\"pad\">" +
      inertial + "</link><link name=\"camera\">" + inertial + "</link>" +
      R"(<joint name="jl" type="prismatic"><parent link="a"/><child link="left"/><axis xyz="1 0 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
<joint name="jr" type="fixed"><parent link="a"/><child link="right"/></joint>
<joint name="jp" type="fixed"><parent link="left"/><child link="pad"/></joint>
<joint name="jc" type="fixed"><parent link="base"/><child link="camera"/></joint>
)";
  xml.insert(xml.find("</robot>"), extra);
  std::vector<std::string> dropped;
  const RobotModel m = io::parse_urdf(xml, "base", "b", "arm.urdf", &dropped);
  EXPECT_EQ(m.dof(), 2);
  std::sort(dropped.begin(), dropped.end());
  EXPECT_EQ(dropped, (std::vector<std::string>{"left", "pad", "right"}));
  // Their mass is left out: link a keeps its own.
  EXPECT_DOUBLE_EQ(m.links()[0].inertia.mass, 1.0);
  // A chain without branches drops nothing.
  io::parse_urdf(with_mass_on_b(two_links("revolute")), "base", "b", "arm.urdf", &dropped);
  EXPECT_TRUE(dropped.empty());
}

TEST(Urdf, ArbitraryAxesAndContinuousJoints) {
  const RobotModel m = io::parse_urdf(with_mass_on_b(two_links("continuous")), "base", "b");
  EXPECT_EQ(m.dof(), 2);
  EXPECT_TRUE(std::isinf(m.links()[1].limits.q_max));
  // Joint a turns about base y: a quarter turn carries link b's origin from +x to -z.
  Kinematics k(m);
  VectorJ q(2);
  q << M_PI / 2, 0.0;
  EXPECT_LT((k.compute_link_positions(q).row(1).transpose() - Eigen::Vector3d(0, 0, -0.1)).norm(), 1e-12);
}

TEST(Urdf, BadInputsAreNamed) {
  expect_error("<robot", "base", "b", "arm.urdf: the URDF does not parse");
  expect_error(two_links("revolute"), "nowhere", "b", "base link 'nowhere' not found");
  expect_error(two_links("revolute"), "base", "nowhere", "tip link 'nowhere' not found");
  expect_error(two_links("revolute"), "b", "a", "tip link 'a' is not connected below base link 'b'");
  expect_error(two_links("floating"), "base", "b", "joint 'jb' has an unsupported type");
  expect_error(two_links("planar"), "base", "b", "joint 'jb' has an unsupported type");
  expect_error(two_links("revolute"), "base", "b", "link 'b' has no mass");
  EXPECT_THROW(io::load_urdf("/nonexistent.urdf", "a", "b"), InvalidInputError);
}

// ---- robot files of URDF arms ------------------------------------------------------------------

namespace {

// The iiwa-like test arm's robot file with its flexibility overlay, and its text with `from`
// replaced by `to` (written next to the URDF so that the reference resolves).
std::string flex_file_text() { return io::read_file(psofnn::testing::data_path("urdf/iiwa14_like_flex.yaml"), "test"); }

RobotModel flex_file_with(const std::string& from, const std::string& to) {
  std::string text = flex_file_text();
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("no '" + from + "' in the robot file");
  text.replace(at, from.size(), to);
  return io::parse_robot(text, "arm.yaml", psofnn::testing::data_path("urdf"));
}

bool same_dynamics(const RobotModel& a, const RobotModel& b) {
  Dynamics da(a), db(b);
  Kinematics ka(a), kb(b);
  std::mt19937_64 rng(5);
  for (int s = 0; s < 5; ++s) {
    const VectorJ q = psofnn::testing::random_vector(rng, a.dof(), 1.5), qd = psofnn::testing::random_vector(rng, a.dof(), 1.0);
    if (da.inverse_dynamics(q, qd, qd) != db.inverse_dynamics(q, qd, qd)) return false;
    if (da.mass_matrix(q) != db.mass_matrix(q)) return false;
    if (!ka.tool_pose(q).isApprox(kb.tool_pose(q), 0.0)) return false;
  }
  return true;
}

}  // namespace

TEST(UrdfRobotFile, OverlaysTheUrdfChainAndNamesWhatItLeavesOut) {
  std::vector<std::string> dropped;
  const RobotModel m = io::load_robot(psofnn::testing::data_path("urdf/iiwa14_like_flex.yaml"), &dropped);
  EXPECT_EQ(m.name(), "iiwa14_like_flex");
  ASSERT_EQ(m.dof(), 7);
  std::sort(dropped.begin(), dropped.end());
  EXPECT_EQ(dropped, (std::vector<std::string>{"finger_left", "finger_right"}));
  // The URDF's limits stay where no overlay replaces them; the overlay adds flexibility and limits.
  EXPECT_DOUBLE_EQ(m.links()[1].limits.q_max, 2.094395);
  EXPECT_DOUBLE_EQ(m.links()[6].limits.tau_max, 40.0);
  EXPECT_DOUBLE_EQ(m.links()[0].limits.qdd_max, 5.0);
  EXPECT_DOUBLE_EQ(m.links()[5].flexibility.stiffness, 2000.0);
  EXPECT_DOUBLE_EQ(m.links()[5].flexibility.rotor_inertia, 0.05);
  // The tool point is the URDF's (0.1 m past the flange); the geometry that of the bare import.
  EXPECT_LT((m.tool() - Eigen::Vector3d(0, 0, 0.145)).norm(), 1e-15);
  const RobotModel urdf = io::load_urdf(psofnn::testing::data_path("urdf/iiwa14_like.urdf"), "iiwa_link_0", "tool_point");
  EXPECT_TRUE(same_dynamics(urdf.rigid(), m.rigid()));
}

TEST(UrdfRobotFile, IsWrittenAsJointFramesAndReadBackBitForBit) {
  const RobotModel a = io::load_robot(psofnn::testing::data_path("urdf/iiwa14_like_flex.yaml")).with_tool_payload(0.3);
  const std::string text = io::robot_to_yaml(a);
  EXPECT_NE(text.find("pre_rotation"), std::string::npos);
  EXPECT_EQ(text.find("convention"), std::string::npos);
  const RobotModel b = io::parse_robot(text);
  EXPECT_EQ(io::robot_to_yaml(b), text);
  EXPECT_FALSE(b.has_dh());
  EXPECT_EQ(b.springs().stiffness, a.springs().stiffness);
  EXPECT_EQ(b.limit(&JointLimits::jerk_max), a.limit(&JointLimits::jerk_max));
  EXPECT_TRUE(same_dynamics(a, b));
}

TEST(UrdfRobotFile, BadEntriesAreNamed) {
  const auto expect = [](const std::function<void()>& call, const std::string& fragment) {
    psofnn::testing::expect_invalid(call, fragment);
  };
  expect([] { flex_file_with("urdf: iiwa14_like.urdf", "urdf: missing.urdf"); }, "arm.yaml: urdf: URDF file");
  expect([] { flex_file_with("tip: tool_point", "tip: nowhere"); }, "tip link 'nowhere' not found");
  expect([] { flex_file_with("urdf: iiwa14_like.urdf", "urdf: \"iiwa\\0.urdf\""); }, "arm.yaml: urdf: URDF file '");
  expect([] { flex_file_with("urdf: iiwa14_like.urdf", "urdf: \"iiwa\\0.urdf\""); }, ".urdf': the path contains a NUL byte");
  expect([] { flex_file_with("base: iiwa_link_0\n", ""); }, "arm.yaml: base: missing required key");
  expect([] { flex_file_with("name: iiwa_link_2,", "name: elbow,"); },
         "links[1].name: the URDF chain's link 1 is 'iiwa_link_2'");
  expect([] { flex_file_with("{name: iiwa_link_7,", "{mass: 2, name: iiwa_link_7,"); }, "links[6].mass: unknown key (known: name, q_min");
  expect([] { flex_file_with("rotor_inertia: 0.05, qdd_max: 8", "qdd_max: 8"); },
         "rotor_inertia: must be positive for a flexible joint");
  expect([] { flex_file_with("  - {name: iiwa_link_7, stiffness: 2000, damping: 1, rotor_inertia: 0.05, qdd_max: 8, jerk_max: 80}\n", ""); },
         "links: must hold one entry per movable joint of the URDF chain (7), got 6");
  expect([] { flex_file_with("qdd_max: 5, jerk_max: 50}", "qdd_max: -5, jerk_max: 50}"); }, "qdd_max");
  expect([] { flex_file_with("name: iiwa14_like_flex", "name: a\nconvention: standard"); }, "convention: unknown key (known: name, gravity, tool, urdf, base, tip, links)");
  // A URDF given where a robot file is expected says what to write instead.
  expect([] { io::load_robot(psofnn::testing::data_path("urdf/iiwa14_like.urdf")); },
         "this is a URDF, not a robot file; a robot file refers to it with the keys urdf");
}

TEST(UrdfRobotFile, JointFramesAreChecked) {
  const RobotModel a = io::parse_urdf(with_mass_on_b(two_links("revolute")), "base", "b");
  const std::string text = io::robot_to_yaml(a);
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  psofnn::testing::expect_invalid([&] { io::parse_robot(with("pre_rotation: [[", "pre_rotation: [[2, 0, 0], [")); },
                                  "3x3");
  psofnn::testing::expect_invalid([&] { io::parse_robot(with("name: r\n", "name: r\nconvention: standard\n")); },
                                  "convention: applies to DH rows only");
  psofnn::testing::expect_invalid([&] { io::parse_robot(with("offset: 0", "offset: nan")); }, "links[0] (a).offset: must be finite");
  // A matrix that is not a rotation is named.
  std::vector<JointGeometry> joints = a.joints();
  joints[1].post_rotation *= 1.01;
  psofnn::testing::expect_invalid([&] { RobotModel::from_joints("r", joints, a.links()); },
                                  "links[1] (b).post_rotation: must be a rotation matrix");
}
