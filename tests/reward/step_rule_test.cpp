// The one step rule on hand-built snapshots: what vehicles are told, where the SUMO-free advance
// puts them, and how a step is judged.
#include "reward/step_rule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace rampmerge::reward {
namespace {

using scenario::LaneGroup;
using scenario::Role;

const Limits kLim;  // dt 0.1 s, a in [-5, 4], v_max 40

VehicleState ramp(int slot, double x, double v) {
  return {slot, Role::kEgo, LaneGroup::kRamp, x, v, 5.0};
}
VehicleState lane(int slot, double x, double v) {
  return {slot, Role::kTraffic, LaneGroup::kTraffic, x, v, 5.0};
}

TEST(StepRule, CommandsClipTheActionAndTheSpeed) {
  const Command c = command_for(lane(1, -50, 25), 9.0, kLim);
  EXPECT_EQ(c.slot, 1);
  EXPECT_EQ(c.accel_mps2, 4.0);
  EXPECT_DOUBLE_EQ(c.speed_mps, 25.4);
  EXPECT_FALSE(c.merges);  // only ramp vehicles merge
  EXPECT_EQ(
      command_for(lane(1, -50, 25), std::numeric_limits<double>::quiet_NaN(), kLim).accel_mps2,
      0.0);
  // a stopping car does not go below 0, a fast one not above v_max
  EXPECT_EQ(command_for(lane(1, -50, 0.2), -5.0, kLim).speed_mps, 0.0);
  EXPECT_EQ(command_for(lane(1, -50, 39.9), 4.0, kLim).speed_mps, 40.0);
}

TEST(StepRule, ARampVehicleMergesInTheStepItsFrontReachesTheGoalLine) {
  // at 20 m/s with a = 0 the front covers exactly 2 m in a step
  EXPECT_TRUE(command_for(ramp(0, -2.0, 20), 0.0, kLim).merges);          // lands on the line
  EXPECT_TRUE(command_for(ramp(0, -2.0 - 1e-10, 20), 0.0, kLim).merges);  // within the tolerance
  EXPECT_FALSE(command_for(ramp(0, -2.0 - 1e-6, 20), 0.0, kLim).merges);
  EXPECT_FALSE(command_for(ramp(0, -10.0, 20), 0.0, kLim).merges);
  // braking changes the reach: (20 + 19.5) / 2 * 0.1 = 1.975 m
  EXPECT_FALSE(command_for(ramp(0, -1.98, 20), -5.0, kLim).merges);
  EXPECT_TRUE(command_for(ramp(0, -1.97, 20), -5.0, kLim).merges);
}

TEST(StepRule, TheAdvanceIsSumosBallisticUpdate) {
  const VehicleState v = ramp(0, -1.97, 20);
  const Command c = command_for(v, -5.0, kLim);
  const VehicleState n = advance(v, c, kLim.dt_s);
  // -1.97 + 1.975 cancels to 0.005: a few ULPs of the operands (an FMA contracted or not, as the
  // build's flags decide: the sanitizer build differed by 2e-17) are many ULPs of the result
  EXPECT_NEAR(n.x_m, -1.97 + 0.5 * (20.0 + 19.5) * 0.1, 1e-15);
  EXPECT_EQ(n.speed_mps, 19.5);
  EXPECT_EQ(n.lane, LaneGroup::kTraffic);  // merged within the step
  EXPECT_EQ(n.slot, 0);
  EXPECT_EQ(n.length_m, 5.0);
  // a car that comes to rest inside the step moves by (v + 0) / 2 dt, as SUMO moves it
  const VehicleState s = lane(1, 0.0, 0.3);
  EXPECT_DOUBLE_EQ(advance(s, command_for(s, -5.0, kLim), 0.1).x_m, 0.015);
}

TEST(StepRule, CommandStepFollowsTheSnapshotOrderAndReadsAccelerationsBySlot) {
  TrafficSnapshot now;
  now.vehicles = {ramp(0, -30, 25), lane(2, -40, 25), lane(5, 10, 25)};
  const std::vector<double> accel{1.0, 99.0, -2.0, 99.0, 99.0, -99.0};
  std::vector<Command> out{Command{}};  // cleared first
  command_step(now, accel, kLim, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].accel_mps2, 1.0);
  EXPECT_EQ(out[1].slot, 2);
  EXPECT_EQ(out[1].accel_mps2, -2.0);
  EXPECT_EQ(out[2].accel_mps2, -5.0);
}

TEST(StepRule, JudgeStepFindsTheMergeAndEndsTheEpisode) {
  TrafficSnapshot before, after;
  before.vehicles = {ramp(0, -1.0, 20), lane(1, -40.0, 20)};
  after = before;
  after.step = 7;
  after.vehicles[0] = advance(before.vehicles[0], command_for(before.vehicles[0], 0.0, kLim), 0.1);
  after.vehicles[1] = advance(before.vehicles[1], command_for(before.vehicles[1], 0.0, kLim), 0.1);
  StepEvents ev;
  EXPECT_EQ(judge_step(before, after, {}, ev), Outcome::kSuccess);
  ASSERT_EQ(ev.merges.size(), 1u);
  EXPECT_NEAR(ev.merges[0].time_in_step_s, 0.05, 1e-12);
  // the same merge onto a traffic body is a collision
  before.vehicles[1].x_m = 1.0;
  after.vehicles[1] = advance(before.vehicles[1], command_for(before.vehicles[1], 0.0, kLim), 0.1);
  EXPECT_EQ(judge_step(before, after, {}, ev), Outcome::kCollision);
  // and at the step limit, with nothing happening, a stall
  TrafficSnapshot a = before;
  a.step = 300;
  a.vehicles = {lane(1, -40.0, 20)};
  TrafficSnapshot b = a;
  b.step = 299;
  EXPECT_EQ(judge_step(b, a, {0.1, 1e-6, 300}, ev), Outcome::kStall);
  EXPECT_EQ(step_rules(config::SceneConfig{}), (StepRules{0.1, 1e-6, 300}));
}

}  // namespace
}  // namespace rampmerge::reward
