// RobotModel construction and validation: every bad input gives an error naming the key and link.
#include <gtest/gtest.h>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/io/robot_file.hpp"
#include "robots.hpp"
#include "support.hpp"

using namespace psofnn;

namespace {

const char* kLink =
    "{a: 0.1, alpha: 0.0, d: 0.0, theta: 0.0, mass: 1.0, com: [0, 0, 0], "
    "inertia: [[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-3]]}";

std::string robot_with(const std::string& second_link, const std::string& extra = "") {
  return "name: test\n" + extra + "links:\n  - " + kLink + "\n  - " + second_link + "\n";
}

void expect_error(const std::string& yaml, const std::string& fragment) {
  try {
    io::parse_robot(yaml, "test.yaml");
    FAIL() << "expected an error containing '" << fragment << "'";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos) << e.what();
  }
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(RobotModel, PresetsLoadWithLimitsAndFlexibility) {
  const RobotModel paper3 = psofnn::testing::paper3();
  EXPECT_EQ(paper3.dof(), 3);
  EXPECT_TRUE(paper3.is_flexible());
  EXPECT_DOUBLE_EQ(paper3.links()[2].limits.tau_max, 2.0);
  EXPECT_DOUBLE_EQ(paper3.links()[0].flexibility.stiffness, 40.0);
  EXPECT_FALSE(paper3.rigid().is_flexible());
  const RobotModel arm7 = psofnn::testing::arm7();
  EXPECT_EQ(arm7.dof(), 7);
  EXPECT_FALSE(arm7.is_flexible());
  EXPECT_EQ(arm7.chain().getNrOfJoints(), 7u);
}

TEST(RobotModel, YamlRoundTripIsExact) {
  std::mt19937_64 rng(11);
  for (const DhConvention c : {DhConvention::Standard, DhConvention::Modified}) {
    const RobotModel a = psofnn::testing::random_chain(rng, 5, c);
    const RobotModel b = io::parse_robot(io::robot_to_yaml(a));
    Dynamics da(a), db(b);
    const VectorJ q = psofnn::testing::random_vector(rng, 5, 1.0);
    EXPECT_EQ(da.mass_matrix(q), db.mass_matrix(q));
    EXPECT_EQ(da.gravity_torques(q), db.gravity_torques(q));
  }
}

TEST(RobotModel, ToolPayloadAddsMassAtTheToolPoint) {
  const RobotModel base = psofnn::testing::paper3().rigid();
  const RobotModel loaded = base.with_tool_payload(0.1);
  EXPECT_DOUBLE_EQ(loaded.links()[2].inertia.mass, 0.38 + 0.1);
  // Gravity torque difference equals the payload's weight times its lever arm.
  Dynamics d0(base), d1(loaded);
  Kinematics k(base);
  VectorJ q(3);
  q << 0.2, 0.4, -0.3;
  const Matrix6J J = k.compute_jacobian(q);
  const VectorJ expected = -J.topRows<3>().transpose() * (0.1 * base.gravity());
  EXPECT_LT((d1.gravity_torques(q) - d0.gravity_torques(q) - expected).norm(), 1e-12);
}

TEST(RobotModel, BadInputsNameTheKeyAndLink) {
  expect_error(robot_with(replace(kLink, "mass: 1.0", "mass: -1.0")), "links[1] (link2).mass: must be positive");
  expect_error(robot_with(replace(kLink, "mass: 1.0", "mass: .nan")), "links[1] (link2).mass: must be finite");
  expect_error(robot_with(replace(kLink, "a: 0.1", "a: .inf")), "links[1].a: must be finite");
  expect_error(robot_with(replace(kLink, "com: [0, 0, 0]", "com: [0, .nan, 0]")), "links[1] (link2).com[1]");
  expect_error(robot_with(replace(kLink, "[0, 1e-3, 0]", "[2e-4, 1e-3, 0]")), "links[1] (link2).inertia: must be symmetric");
  expect_error(robot_with(replace(kLink, "[[1e-3, 0, 0]", "[[-1e-3, 0, 0]")), "must be positive definite");
  expect_error(robot_with(replace(kLink, "[[1e-3, 0, 0]", "[[5e-3, 0, 0]")), "triangle inequality");
  expect_error(robot_with(replace(kLink, "mass: 1.0", "mass: 1.0, q_min: 1.0, q_max: -1.0")),
               "links[1] (link2).q_min: must not exceed q_max");
  expect_error(robot_with(replace(kLink, "mass: 1.0", "mass: 1.0, qd_max: -2")), "links[1] (link2).qd_max: must be positive");
  expect_error(robot_with(replace(kLink, "mass: 1.0", "mass: 1.0, tau_max: 0")), "links[1] (link2).tau_max: must be positive");
  expect_error(robot_with(replace(kLink, "mass: 1.0", "mass: 1.0, stiffness: 10")),
               "links[1] (link2).rotor_inertia: must be positive for a flexible joint");
  expect_error(robot_with(replace(kLink, "mass: 1.0", "mass: 1.0, stiffness: -1, rotor_inertia: 1")),
               "links[1] (link2).stiffness: must be >= 0");
  expect_error(robot_with(replace(kLink, "mass: 1.0, ", "")), "links[1].mass: missing required key");
  expect_error(robot_with(replace(kLink, "mass: 1.0", "mass: 1.0, colour: red")), "links[1].colour: unknown key");
  expect_error(robot_with(replace(kLink, "com: [0, 0, 0]", "com: [0, 0]")), "links[1].com: must be a list of 3 numbers");
  expect_error(robot_with(replace(kLink, "mass: 1.0", "mass: heavy")), "links[1].mass: must be a number, got 'heavy'");
  expect_error(robot_with(replace(kLink, "a: 0.1", "a: 0.1, type: spherical")), "links[1].type: must be one of revolute, prismatic, got 'spherical'");
  expect_error(robot_with(kLink, "convention: craig\n"), "convention: must be one of standard, modified, got 'craig'");
  expect_error(robot_with(kLink, "gravity: [0, 0]\n"), "gravity: must be a list of 3 numbers");
  expect_error(robot_with(kLink, "speed: 3\n"), "speed: unknown key");
  expect_error("name: x\n", "links: missing required key");
  expect_error("links: [", "invalid YAML");
}

TEST(RobotModel, ConstructionFromDhValidates) {
  std::vector<LinkSpec> links(1);
  links[0].inertia = {1.0, Eigen::Vector3d::Zero(), 1e-3 * Eigen::Matrix3d::Identity()};
  links[0].dh.alpha = std::nan("");
  EXPECT_THROW(RobotModel::from_dh("x", DhConvention::Standard, links), InvalidInputError);
  EXPECT_THROW(RobotModel::from_dh("x", DhConvention::Standard, {}), InvalidInputError);
  links[0].dh.alpha = 0.0;
  EXPECT_THROW(RobotModel::from_dh("x", DhConvention::Standard, std::vector<LinkSpec>(kMaxDof + 1, links[0])),
               InvalidInputError);
  EXPECT_THROW(RobotModel::from_dh("x", DhConvention::Standard, links, Eigen::Vector3d(0, std::nan(""), 0)),
               InvalidInputError);
  EXPECT_THROW(psofnn::testing::paper3().with_tool_payload(-0.1), InvalidInputError);
  EXPECT_THROW(io::load_robot("/nonexistent/robot.yaml"), InvalidInputError);
}
