// URDF import against the equivalent modified-DH model (a URDF link frame is the Craig frame),
// fixed-joint merging, and every documented error.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <sstream>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/io/robot_file.hpp"
#include "robots.hpp"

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
