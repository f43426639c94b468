#include "tt/core/rest.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace tt {
namespace {

TEST(Rest, BelowBothThresholdsIsRest) {
  const RestThresholds rest{0.02, 0.2};
  EXPECT_FALSE(why_moving(Vec3::Zero(), Vec3::Zero(), rest));
  EXPECT_FALSE(why_moving(Vec3(0.0199, 0, 0), Vec3(0, 0, 0.199), rest));
}

TEST(Rest, EitherSpeedAtOrOverItsThresholdIsMotionAndSaysSo) {
  const RestThresholds rest{0.02, 0.2};
  // The norm counts, not a component: 0.015 in two axes is 0.0212 m/s.
  const auto translating = why_moving(Vec3(0.015, 0.015, 0), Vec3::Zero(), rest);
  ASSERT_TRUE(translating);
  EXPECT_NE(translating->find("0.0212 m/s"), std::string::npos) << *translating;
  const auto turning = why_moving(Vec3::Zero(), Vec3(0.2, 0, 0), rest);
  ASSERT_TRUE(turning);
  EXPECT_NE(turning->find("0.2 rad/s"), std::string::npos) << *turning;
}

TEST(Rest, AVelocityThatIsNotFiniteIsNotRest) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(why_moving(Vec3(nan, 0, 0), Vec3::Zero(), RestThresholds{}));
  EXPECT_TRUE(why_moving(Vec3::Zero(), Vec3(0, std::numeric_limits<double>::infinity(), 0), RestThresholds{}));
}

}  // namespace
}  // namespace tt
