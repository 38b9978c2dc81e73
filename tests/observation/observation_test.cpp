#include "observation/observation.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rampmerge::observation {
namespace {

using scenario::LaneGroup;
using scenario::Role;

VehicleState veh(int slot, Role role, LaneGroup lane, double x, double v, double len = 5.0) {
  return {slot, role, lane, x, v, len};
}

// scaled value of raw v on range r, computed independently of scale()
float expect_scaled(double v, double lo, double hi) {
  const double c = std::fmin(std::fmax(v, lo), hi);
  return static_cast<float>((c - lo) / (hi - lo) * 2.0 - 1.0);
}

TEST(Observation, ThreeVehicleMergeStateMatchesTableOne) {
  // ego at -40 m doing 24 m/s; R front at -46 (gap 1 m behind ego's rear at -45), F front at -28
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -40.0, 24.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -46.0, 27.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -28.0, 22.0, 4.5)};
  const Observation o = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0]);
  ASSERT_EQ(o.size, 6);
  EXPECT_DOUBLE_EQ(o.raw[0], 1.0);   // gap to rear: -40 - 5 - (-46)
  EXPECT_DOUBLE_EQ(o.raw[1], 3.0);   // rear closing: 27 - 24
  EXPECT_DOUBLE_EQ(o.raw[2], 7.5);   // gap to front: -28 - 4.5 - (-40)
  EXPECT_DOUBLE_EQ(o.raw[3], 2.0);   // front closing: 24 - 22
  EXPECT_DOUBLE_EQ(o.raw[4], 40.0);  // distance to goal
  EXPECT_DOUBLE_EQ(o.raw[5], 24.0);  // speed
  EXPECT_FLOAT_EQ(o.scaled[0], expect_scaled(1.0, -2.5, 30));
  EXPECT_FLOAT_EQ(o.scaled[1], expect_scaled(3.0, -10, 10));
  EXPECT_FLOAT_EQ(o.scaled[4], expect_scaled(40.0, -160, 150));
  EXPECT_FLOAT_EQ(o.scaled[5], expect_scaled(24.0, 0, 40));
  for (int i = 0; i < o.size; ++i) {
    EXPECT_GE(o.scaled[i], -1.0f);
    EXPECT_LE(o.scaled[i], 1.0f);
  }
}

TEST(Observation, ValuesAreClippedToTheirRanges) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -155.0, 39.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -200.0, 10.0),   // gap 40 m: > 30
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -152.0, 25.0)};  // overlap 2 m
  s.vehicles[2].length_m = 8.0;  // gap -155 ... front rear at -160: gap = -160 - (-155) = -5 < -2.5
  const Observation o = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0]);
  EXPECT_DOUBLE_EQ(o.raw[0], 40.0);
  EXPECT_FLOAT_EQ(o.scaled[0], 1.0f);   // clipped at 30
  EXPECT_FLOAT_EQ(o.scaled[1], -1.0f);  // closing 10 - 39 = -29, clipped at -10
  EXPECT_DOUBLE_EQ(o.raw[2], -5.0);
  EXPECT_FLOAT_EQ(o.scaled[2], -1.0f);  // clipped at -2.5
  EXPECT_FLOAT_EQ(o.scaled[3], 1.0f);   // 39 - 25 = 14, clipped at 10
  EXPECT_FLOAT_EQ(o.scaled[4], 1.0f);   // goal gap 155, clipped at 150
}

TEST(Observation, MissingVehicleReadsAsGap100AndNoClosing) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -30.0, 25.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -50.0, 25.0)};
  const Observation o = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0]);
  EXPECT_DOUBLE_EQ(o.raw[2], 100.0);  // no traffic vehicle ahead
  EXPECT_DOUBLE_EQ(o.raw[3], 0.0);
  EXPECT_FLOAT_EQ(o.scaled[2], 1.0f);
  EXPECT_FLOAT_EQ(o.scaled[3], 0.0f);
}

TEST(Observation, FullScenePlaceholderWhenFrontMergeLeadsAllTraffic) {
  // the front merge vehicle is ahead of every traffic vehicle: it sees a placeholder 100 m ahead
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -60.0, 25.0),
                veh(1, Role::kFrontMerge, LaneGroup::kRamp, -45.0, 20.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -70.0, 25.0),
                veh(3, Role::kTraffic, LaneGroup::kTraffic, -52.0, 25.0)};
  const Observation f = observe_merge(SceneKind::kFullScene, s, s.vehicles[1]);
  ASSERT_EQ(f.size, 7);
  EXPECT_DOUBLE_EQ(f.raw[0], -45.0 - 5.0 - (-52.0));  // rear traffic: slot 3
  EXPECT_DOUBLE_EQ(f.raw[1], 5.0);
  EXPECT_DOUBLE_EQ(f.raw[2], 100.0);  // placeholder
  EXPECT_DOUBLE_EQ(f.raw[3], 0.0);
  EXPECT_FLOAT_EQ(f.scaled[6], 1.0f);  // no vehicle ahead on the ramp: TIV 100/20 clipped to 2.5
  // the ego's own-lane leader is the front merge vehicle: TIV = (-45 - 5 + 60) / 25
  const Observation e = observe_merge(SceneKind::kFullScene, s, s.vehicles[0]);
  EXPECT_DOUBLE_EQ(e.raw[6], 10.0 / 25.0);
  EXPECT_FLOAT_EQ(e.scaled[6], expect_scaled(0.4, 0, 2.5));
}

TEST(Observation, TrafficStateSeesTheEgoTivAndTimeToGoal) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -30.0, 20.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -40.0, 25.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -20.0, 30.0)};
  // R is behind the ego: gap = -30 - 5 - (-40) = 5, closing 25 - 20, proximity -1
  const Observation r = observe_traffic(SceneKind::kThreeVehicle, s, s.vehicles[1]);
  ASSERT_EQ(r.size, 5);
  EXPECT_DOUBLE_EQ(r.raw[0], 5.0);
  EXPECT_DOUBLE_EQ(r.raw[1], 5.0);
  EXPECT_DOUBLE_EQ(r.raw[2], (-20.0 - 5.0 + 40.0) / 25.0);  // TIV to F
  EXPECT_DOUBLE_EQ(r.raw[3], 40.0 / 25.0);                  // time to goal
  EXPECT_DOUBLE_EQ(r.raw[4], -1.0);
  // F is ahead of the ego: gap = -20 - 5 - (-30) = 5, closing 20 - 30, proximity +1
  const Observation f = observe_traffic(SceneKind::kThreeVehicle, s, s.vehicles[2]);
  EXPECT_DOUBLE_EQ(f.raw[0], 5.0);
  EXPECT_DOUBLE_EQ(f.raw[1], -10.0);
  EXPECT_DOUBLE_EQ(f.raw[2], 100.0 / 30.0);  // nobody ahead: gap 100
  EXPECT_FLOAT_EQ(f.scaled[2], 1.0f);
  EXPECT_FLOAT_EQ(f.scaled[3], expect_scaled(20.0 / 30.0, 0, 3));
  EXPECT_FLOAT_EQ(f.scaled[4], 1.0f);
}

TEST(Observation, FullSceneTrafficSeesBothMergeVehicles) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -60.0, 25.0),
                veh(1, Role::kFrontMerge, LaneGroup::kRamp, -20.0, 25.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -40.0, 28.0)};
  const Observation o = observe_traffic(SceneKind::kFullScene, s, s.vehicles[2]);
  ASSERT_EQ(o.size, 8);
  EXPECT_DOUBLE_EQ(o.raw[0], -40.0 - 5.0 + 60.0);  // ego behind
  EXPECT_DOUBLE_EQ(o.raw[1], 25.0 - 28.0);
  EXPECT_DOUBLE_EQ(o.raw[2], -20.0 - 5.0 + 40.0);  // front merge ahead
  EXPECT_DOUBLE_EQ(o.raw[3], 28.0 - 25.0);
  EXPECT_DOUBLE_EQ(o.raw[6], 1.0);   // ahead of the ego
  EXPECT_DOUBLE_EQ(o.raw[7], -1.0);  // behind the front merge vehicle
  // once the front merge vehicle has merged it is an own-lane leader, not a next-lane vehicle
  s.vehicles[1].lane = LaneGroup::kTraffic;
  const Observation m = observe_traffic(SceneKind::kFullScene, s, s.vehicles[2]);
  EXPECT_DOUBLE_EQ(m.raw[2], 100.0);
  EXPECT_DOUBLE_EQ(m.raw[4], 15.0 / 28.0);
}

TEST(Observation, TwoVehicleMergeStateHasFourValues) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -50.0, 25.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -58.0, 27.0)};
  const Observation o = observe_merge(SceneKind::kTwoVehicle, s, s.vehicles[0]);
  ASSERT_EQ(o.size, 4);
  EXPECT_DOUBLE_EQ(o.raw[0], -8.0);  // traffic 8 m behind, front to front
  EXPECT_DOUBLE_EQ(o.raw[1], 2.0);
  EXPECT_DOUBLE_EQ(o.raw[2], 50.0);
  EXPECT_DOUBLE_EQ(o.raw[3], 25.0);
  EXPECT_EQ(merge_names(SceneKind::kTwoVehicle).size(), 4u);
  EXPECT_EQ(traffic_names(SceneKind::kFullScene).size(), 8u);
}

TEST(Observation, TivAtStandstill) {
  TrafficSnapshot s;
  s.vehicles = {veh(1, Role::kTraffic, LaneGroup::kTraffic, -40.0, 0.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -30.0, 0.0)};
  EXPECT_TRUE(std::isinf(tiv_to_leader(s, s.vehicles[0])));
  s.vehicles[1].x_m = -37.0;  // overlapping
  EXPECT_EQ(tiv_to_leader(s, s.vehicles[0]), 0.0);
}

}  // namespace
}  // namespace rampmerge::observation
