#include "core/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rampmerge {
namespace {

TEST(Kinematics, ClipsActionsAndSpeeds) {
  const Limits lim;
  EXPECT_EQ(clip_accel(9.0, lim), 4.0);
  EXPECT_EQ(clip_accel(-9.0, lim), -5.0);
  EXPECT_EQ(clip_accel(std::numeric_limits<double>::quiet_NaN(), lim), 0.0);
  EXPECT_EQ(next_speed(0.2, -5.0, lim), 0.0);
  EXPECT_EQ(next_speed(39.9, 4.0, lim), 40.0);
}

TEST(Kinematics, AdvanceIsTheBallisticUpdate) {
  const Limits lim;
  const Motion m1 = advance({-50.0, 25.0}, 4.0, lim);
  EXPECT_DOUBLE_EQ(m1.v_mps, 25.4);
  EXPECT_DOUBLE_EQ(m1.x_m, -50.0 + 0.5 * (25.0 + 25.4) * 0.1);
  // a car that comes to rest inside the step moves (v + 0) / 2 * dt, as SUMO does
  const Motion m2 = advance({0.0, 0.3}, -5.0, lim);
  EXPECT_EQ(m2.v_mps, 0.0);
  EXPECT_DOUBLE_EQ(m2.x_m, 0.015);
}

TEST(Kinematics, CrossingTimeSolvesTheInStepMotion) {
  const double dt = 0.1;
  // constant speed: 1 m to go at 20 m/s
  auto t = crossing_time(-1.0, 20.0, 1.0, 20.0, 0.0, dt);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 0.05, 1e-15);
  // accelerating: the position at the returned time is the line
  t = crossing_time(-1.2, 20.0, -1.2 + 0.5 * (20.0 + 20.4) * dt, 20.4, 0.0, dt);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(position_within_step(-1.2, 20.0, 20.4, *t, dt), 0.0, 1e-12);
  // no crossing
  EXPECT_FALSE(crossing_time(-5.0, 20.0, -3.0, 20.0, 0.0, dt).has_value());
  EXPECT_FALSE(crossing_time(0.5, 20.0, 2.5, 20.0, 0.0, dt).has_value());
}

}  // namespace
}  // namespace rampmerge
