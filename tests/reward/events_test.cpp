#include "reward/events.hpp"

#include <gtest/gtest.h>

namespace rampmerge::reward {
namespace {

using scenario::LaneGroup;
using scenario::Role;

constexpr double kDt = 0.1;
constexpr double kTol = 1e-6;

VehicleState veh(int slot, Role role, LaneGroup lane, double x, double v, double len = 5.0) {
  return {slot, role, lane, x, v, len};
}

// One step of an ego crossing the goal line at constant 20 m/s (from -1 to +1: crossing at
// t = 0.05 s) next to a traffic vehicle at constant speed whose front is at `x_at_crossing` then.
StepEvents crossing_next_to(double x_at_crossing, double traffic_speed = 20.0) {
  TrafficSnapshot before, after;
  const double x0 = x_at_crossing - traffic_speed * 0.05;
  before.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -1.0, 20.0),
                     veh(1, Role::kTraffic, LaneGroup::kTraffic, x0, traffic_speed)};
  after.vehicles = {
      veh(0, Role::kEgo, LaneGroup::kTraffic, 1.0, 20.0),
      veh(1, Role::kTraffic, LaneGroup::kTraffic, x0 + traffic_speed * kDt, traffic_speed)};
  StepEvents ev;
  detect_events(before, after, kDt, kTol, ev);
  return ev;
}

// The same crossing with the traffic vehicle in `before` and `after` lanes: SUMO's drivers
// (`sumo` traffic) may change lanes, which SUMO does at the end of a step, after moving them.
StepEvents crossing_with_lanes(double x_at_crossing, LaneGroup before_lane, LaneGroup after_lane) {
  TrafficSnapshot before, after;
  const double x0 = x_at_crossing - 20.0 * 0.05;
  before.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -1.0, 20.0),
                     veh(1, Role::kTraffic, before_lane, x0, 20.0)};
  after.vehicles = {veh(0, Role::kEgo, LaneGroup::kTraffic, 1.0, 20.0),
                    veh(1, Role::kTraffic, after_lane, x0 + 20.0 * kDt, 20.0)};
  StepEvents ev;
  detect_events(before, after, kDt, kTol, ev);
  return ev;
}

// A merge collision when the traffic vehicle has left the lane (docs/model.md §6): one that was in
// another lane at the step's start drove the whole step beside the goal's target lane, so an
// overlap along x is no collision; one that leaves in the very step drove it in the traffic lane
// up to the step's end, so the overlap at the crossing instant is one.
TEST(Events, AVehicleThatLeftTheTrafficLaneIsNoMergePointFoe) {
  EXPECT_TRUE(crossing_with_lanes(-2.0, LaneGroup::kOther, LaneGroup::kOther).collisions.empty());
  EXPECT_TRUE(crossing_with_lanes(0.0, LaneGroup::kOther, LaneGroup::kOther).collisions.empty());
  const StepEvents leaving = crossing_with_lanes(-2.0, LaneGroup::kTraffic, LaneGroup::kOther);
  ASSERT_EQ(leaving.collisions.size(), 1u);
  EXPECT_EQ(leaving.collisions[0].kind, CollisionKind::kMergePoint);
  EXPECT_NEAR(leaving.collisions[0].overlap_m, 3.0, 1e-9);
  // and in another lane at the step's end it is in no in-lane collision with the merged ego
  EXPECT_TRUE(crossing_with_lanes(-30.0, LaneGroup::kOther, LaneGroup::kOther).collisions.empty());
  TrafficSnapshot side;
  side.vehicles = {veh(0, Role::kEgo, LaneGroup::kTraffic, 10.0, 20.0),
                   veh(1, Role::kTraffic, LaneGroup::kOther, 8.0, 20.0)};
  StepEvents ev;
  detect_events(side, side, kDt, kTol, ev);
  EXPECT_TRUE(ev.collisions.empty());
  side.vehicles[1].lane = LaneGroup::kTraffic;  // the same bodies in one lane do collide
  detect_events(side, side, kDt, kTol, ev);
  EXPECT_EQ(ev.collisions.size(), 1u);
}

TEST(Events, MergeIsDetectedAtTheInterpolatedCrossing) {
  const StepEvents ev = crossing_next_to(-30.0);
  ASSERT_EQ(ev.merges.size(), 1u);
  EXPECT_EQ(ev.merges[0].slot, 0);
  EXPECT_NEAR(ev.merges[0].time_in_step_s, 0.05, 1e-12);
  EXPECT_TRUE(ev.collisions.empty());
}

TEST(Events, BumpersJustTouchingAtTheMergeIsNoCollision) {
  // traffic front exactly at the ego's rear (-5) at the crossing instant, or its rear exactly at 0
  EXPECT_TRUE(crossing_next_to(-5.0).collisions.empty());
  EXPECT_TRUE(crossing_next_to(5.0).collisions.empty());
}

TEST(Events, OneCentimetreOfOverlapAtTheMergeCollides) {
  const StepEvents behind = crossing_next_to(-4.99);
  ASSERT_EQ(behind.collisions.size(), 1u);
  EXPECT_EQ(behind.collisions[0].kind, CollisionKind::kMergePoint);
  EXPECT_NEAR(behind.collisions[0].overlap_m, 0.01, 1e-9);
  EXPECT_EQ(behind.collisions[0].at_fault_slot, 1);  // the traffic vehicle's front is behind

  const StepEvents ahead = crossing_next_to(4.99);
  ASSERT_EQ(ahead.collisions.size(), 1u);
  EXPECT_EQ(ahead.collisions[0].at_fault_slot, 0);  // the ego's front is behind
}

TEST(Events, MergePointUsesPositionsInsideTheStep) {
  // at the end of the step the traffic vehicle (40 m/s) has moved past the ego's rear; at the
  // crossing instant it was 0.5 m clear of it: no merge-point collision, but an in-lane one at the
  // end of the step, where it overlaps the merged ego
  TrafficSnapshot before, after;
  before.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -1.0, 20.0),
                     veh(1, Role::kTraffic, LaneGroup::kTraffic, -7.5, 40.0)};
  after.vehicles = {veh(0, Role::kEgo, LaneGroup::kTraffic, 1.0, 20.0),
                    veh(1, Role::kTraffic, LaneGroup::kTraffic, -3.5, 40.0)};
  StepEvents ev;
  detect_events(before, after, kDt, kTol, ev);
  ASSERT_EQ(ev.collisions.size(), 1u);
  EXPECT_EQ(ev.collisions[0].kind, CollisionKind::kInLane);
  EXPECT_EQ(ev.collisions[0].at_fault_slot, 1);
  EXPECT_NEAR(ev.collisions[0].overlap_m, 0.5, 1e-12);
}

TEST(Events, InLaneFaultGoesToTheFollower) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -80.0, 20.0),
                veh(3, Role::kTraffic, LaneGroup::kTraffic, -20.0, 25.0),
                veh(4, Role::kTraffic, LaneGroup::kTraffic, -24.99, 30.0)};
  StepEvents ev;
  detect_events(s, s, kDt, kTol, ev);
  ASSERT_EQ(ev.collisions.size(), 1u);
  EXPECT_EQ(ev.collisions[0].first_slot, 3);
  EXPECT_EQ(ev.collisions[0].second_slot, 4);
  EXPECT_EQ(ev.collisions[0].at_fault_slot, 4);
  // touching is not a collision
  s.vehicles[2].x_m = -25.0;
  detect_events(s, s, kDt, kTol, ev);
  EXPECT_TRUE(ev.collisions.empty());
}

TEST(Events, VehiclesInDifferentLanesDoNotCollideInLane) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -20.0, 20.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -20.0, 20.0)};
  StepEvents ev;
  detect_events(s, s, kDt, kTol, ev);
  EXPECT_TRUE(ev.collisions.empty());
  EXPECT_TRUE(ev.merges.empty());
}

TEST(Events, BodyOverlap) {
  EXPECT_DOUBLE_EQ(body_overlap(0.0, 5.0, -5.0, 5.0), 0.0);
  EXPECT_DOUBLE_EQ(body_overlap(0.0, 5.0, -4.0, 5.0), 1.0);
  EXPECT_DOUBLE_EQ(body_overlap(0.0, 5.0, 2.0, 10.0), 5.0);  // one body inside the other
  EXPECT_LT(body_overlap(0.0, 5.0, 20.0, 5.0), 0.0);
}

}  // namespace
}  // namespace rampmerge::reward
