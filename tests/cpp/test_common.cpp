#include <gtest/gtest.h>

#include <cmath>

#include "psofnn/common.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::AllocationCounter;
using testing::invalid_input;

enum class Colour { Red, Green, Blue };
constexpr Named<Colour> kColourNames[] = {{"red", Colour::Red}, {"green", Colour::Green}};

TEST(NameTable, NamesAndValuesComeFromTheOneTable) {
  EXPECT_STREQ(name_of(kColourNames, Colour::Green), "green");
  EXPECT_STREQ(name_of(kColourNames, Colour::Blue), "unknown");
  EXPECT_EQ(value_of(kColourNames, "red", "colour"), Colour::Red);
  EXPECT_EQ(invalid_input([] { value_of(kColourNames, "blue", "paint.colour"); }),
            "paint.colour: must be one of red, green, got 'blue'");
}

TEST(Require, ScalarChecksNameTheKeyAndTheValue) {
  EXPECT_EQ(invalid_input([] { require_positive(0.0, "gain"); }), "gain: must be finite and > 0, got 0");
  EXPECT_EQ(invalid_input([] { require_positive(INFINITY, "gain"); }), "gain: must be finite and > 0, got inf");
  EXPECT_EQ(invalid_input([] { require_nonnegative(-1.5, "mass"); }), "mass: must be finite and >= 0, got -1.5");
  EXPECT_EQ(invalid_input([] { require_finite(NAN, "start"); }), "start: must be finite, got nan");
  EXPECT_EQ(invalid_input([] { require_positive_joints(VectorJ(Eigen::Vector2d(1.0, 0.0)), 2, "kp", false); }),
            "kp[1]: must be finite and > 0, got 0");
}

TEST(Require, PassingChecksOnLiteralKeysAllocateNothing) {
  const Eigen::Vector3d v(1.0, 2.0, 3.0);
  const VectorJ joints = v;
  const AllocationCounter counter;
  require(true, "key", "must hold", 1.0);
  require_positive(1.0, "key");
  require_nonnegative(0.0, "key");
  require_finite(1.0, "key");
  require_finite(v, "key");
  require_size(v.size(), 3, "key");
  require_positive_joints(joints, 3, "controller.motor_side_stiffness", false);
  require_nonnegative_joints(joints, 3, "controller.motor_side_damping", false);
  const Colour colour = value_of(kColourNames, "green", "colour");
  const std::size_t allocations = counter.count();
  EXPECT_EQ(colour, Colour::Green);
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace psofnn
