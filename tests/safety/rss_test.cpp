// RSS distances, margins and TTC, and the RSS shield, on plain snapshots (pure functions).
#include "safety/rss.hpp"

#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "safety/shield.hpp"

namespace rampmerge::safety {
namespace {

using scenario::LaneGroup;
using scenario::Role;

VehicleState vehicle(int slot, Role role, LaneGroup lane, double x, double v) {
  return {slot, role, lane, x, v, 5.0};
}

TEST(Rss, SafeDistanceMatchesHandComputedValues) {
  const RssParams p;  // rho 1 s, a_max 3.5, b_min 4, b_max 8
  // equal speeds 25 m/s: 25 + 1.75 + 28.5^2 / 8 - 25^2 / 16
  EXPECT_DOUBLE_EQ(rss_safe_distance(25.0, 25.0, p), 89.21875);
  // a stopped leader, rear at 10 m/s: 10 + 1.75 + 13.5^2 / 8
  EXPECT_DOUBLE_EQ(rss_safe_distance(10.0, 0.0, p), 34.53125);
  // rho = 0: only the braking distances, 20^2 / 8 - 20^2 / 16
  RssParams instant = p;
  instant.rho_s = 0.0;
  EXPECT_DOUBLE_EQ(rss_safe_distance(20.0, 20.0, instant), 25.0);
  // a front car much faster than a stopped rear car: clipped at 0
  EXPECT_EQ(rss_safe_distance(0.0, 30.0, p), 0.0);
}

TEST(Rss, TimeToCollisionOnlyWhileClosing) {
  EXPECT_DOUBLE_EQ(time_to_collision(10.0, 25.0, 20.0), 2.0);
  EXPECT_EQ(time_to_collision(10.0, 20.0, 25.0), kInf);
  EXPECT_EQ(time_to_collision(10.0, 20.0, 20.0), kInf);
  EXPECT_EQ(time_to_collision(-1.0, 25.0, 20.0), 0.0);  // already overlapping
  EXPECT_EQ(time_to_collision(-1.0, 20.0, 20.0), 0.0);  // in contact at equal speeds: collided
  EXPECT_EQ(time_to_collision(0.0, 20.0, 25.0), 0.0);
}

TEST(Rss, MarginsToTheNewLeaderAndFollower) {
  const RssParams p;
  TrafficSnapshot s;
  s.vehicles = {vehicle(0, Role::kEgo, LaneGroup::kTraffic, 2.0, 25.0),
                vehicle(1, Role::kTraffic, LaneGroup::kTraffic, -10.0, 30.0),
                vehicle(2, Role::kTraffic, LaneGroup::kTraffic, 30.0, 25.0),
                vehicle(3, Role::kTraffic, LaneGroup::kTraffic, 80.0, 25.0),
                vehicle(4, Role::kFrontMerge, LaneGroup::kRamp, 20.0, 25.0)};  // not in the lane
  const RssCheck c = check_in_traffic_lane(s, s.vehicles[0], p);
  EXPECT_EQ(c.leader_slot, 2);
  EXPECT_EQ(c.follower_slot, 1);
  EXPECT_DOUBLE_EQ(c.front_margin_m, (30.0 - 5.0 - 2.0) - 89.21875);
  // the follower at 30 m/s behind the ego at 25: gap 2 - 5 + 10 = 7
  EXPECT_DOUBLE_EQ(c.rear_margin_m, 7.0 - rss_safe_distance(30.0, 25.0, p));
  EXPECT_DOUBLE_EQ(c.ttc_s, 7.0 / 5.0);
  EXPECT_TRUE(c.violated());

  // alone in the lane: nothing to violate
  TrafficSnapshot alone;
  alone.vehicles = {s.vehicles[0]};
  const RssCheck a = check_in_traffic_lane(alone, alone.vehicles[0], p);
  EXPECT_EQ(a.margin_m(), kInf);
  EXPECT_FALSE(a.violated());
}

TEST(Rss, EpisodeFoldCountsTheMergeInstantAndTheTimeInViolation) {
  const RssParams p;
  EpisodeSafety acc;
  TrafficSnapshot s;
  // on the ramp: nothing counted yet
  s.vehicles = {vehicle(0, Role::kEgo, LaneGroup::kRamp, -1.0, 25.0),
                vehicle(1, Role::kTraffic, LaneGroup::kTraffic, -20.0, 25.0)};
  observe_ego(s, 0, 0.1, p, acc);
  EXPECT_FALSE(acc.merged);
  // merged 15 m ahead of the follower's front (gap 10 m): violated
  s.vehicles = {vehicle(0, Role::kEgo, LaneGroup::kTraffic, 0.5, 25.0),
                vehicle(1, Role::kTraffic, LaneGroup::kTraffic, -14.5, 25.0)};
  observe_ego(s, 0, 0.1, p, acc);
  EXPECT_TRUE(acc.merged);
  EXPECT_TRUE(acc.violated_at_merge);
  EXPECT_DOUBLE_EQ(acc.margin_at_merge_m, 10.0 - 89.21875);
  // the follower has dropped back far enough: no more violation, the minimum stays
  s.vehicles[0].x_m = 100.0;
  observe_ego(s, 0, 0.1, p, acc);
  EXPECT_DOUBLE_EQ(acc.violation_time_s, 0.1);
  EXPECT_DOUBLE_EQ(acc.min_margin_m, 10.0 - 89.21875);
  EXPECT_EQ(acc.min_ttc_s, kInf);  // equal speeds never close
}

TEST(Shield, PredictedMarginAtTheMergeFollowsTheKinematics) {
  const RssParams p;
  const Limits lim;
  TrafficSnapshot s;
  // the ego 10 m before the goal at 10 m/s reaches it after exactly 1 s at a = 0; the traffic
  // car at 20 m/s is then at -10, 5 m behind the ego's rear
  s.vehicles = {vehicle(0, Role::kEgo, LaneGroup::kRamp, -10.0, 10.0),
                vehicle(1, Role::kTraffic, LaneGroup::kTraffic, -30.0, 20.0)};
  const auto m = predicted_merge_margin(s, s.vehicles[0], 0.0, lim, 300, p);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(*m, 5.0 - rss_safe_distance(20.0, 10.0, p), 1e-9);
  // not at the goal within 5 steps
  EXPECT_FALSE(predicted_merge_margin(s, s.vehicles[0], 0.0, lim, 5, p).has_value());
}

struct Fixed final : policy::Policy {
  double a = 0.0;
  double act(const policy::PolicyInput&, Rng&) override { return a; }
  std::string name() const override { return "fixed"; }
};

double shielded(RssShield& shield, const TrafficSnapshot& s, int step = 0) {
  const observation::Observation obs{};
  const scenario::VehicleSpec spec{};
  Rng rng(1);
  return shield.act({obs, s, s.vehicles[0], spec, step}, rng);
}

TEST(Shield, LeavesASafeControllerAlone) {
  Fixed inner;
  inner.a = 1.5;
  RssShield shield(inner, Limits{}, 300, RssParams{});
  TrafficSnapshot s;
  s.vehicles = {vehicle(0, Role::kEgo, LaneGroup::kRamp, -50.0, 25.0),
                vehicle(1, Role::kTraffic, LaneGroup::kTraffic, -400.0, 25.0),
                vehicle(2, Role::kTraffic, LaneGroup::kTraffic, 300.0, 25.0)};
  EXPECT_EQ(shielded(shield, s), 1.5);
  EXPECT_EQ(shield.interventions(), 0);
}

TEST(Shield, ReplacesAnActionPredictedToViolateAndStaysInTheLimits) {
  Fixed inner;
  inner.a = 0.0;
  const Limits lim;
  const RssParams p;
  RssShield shield(inner, lim, 300, p);
  // at a = 0 the ego lands right beside a car at its own speed; braking or accelerating hard
  // moves the merge away from it
  TrafficSnapshot s;
  s.vehicles = {vehicle(0, Role::kEgo, LaneGroup::kRamp, -50.0, 25.0),
                vehicle(1, Role::kTraffic, LaneGroup::kTraffic, -48.0, 25.0)};
  const double a = shielded(shield, s);
  EXPECT_NE(a, 0.0);
  EXPECT_EQ(shield.interventions(), 1);
  const auto m0 = predicted_merge_margin(s, s.vehicles[0], 0.0, lim, 300, p);
  const auto m1 = predicted_merge_margin(s, s.vehicles[0], a, lim, 300, p);
  ASSERT_TRUE(m0 && m1);
  EXPECT_LT(*m0, 0.0);
  EXPECT_GE(*m1, 0.0);  // braking lets the car go ahead and merges slower behind it: RSS-safe
  EXPECT_LT(a, 0.0);
  // and it is the safe action of the grid closest to the controller's: the next one up is not
  EXPECT_LT(*predicted_merge_margin(s, s.vehicles[0], a + 0.5, lim, 300, p), 0.0);

  // whatever it sees, the shield answers within [a_min, a_max]
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    inner.a = uniform(rng, -20.0, 20.0);
    s.vehicles = {vehicle(0, Role::kEgo, LaneGroup::kRamp, uniform(rng, -150.0, -1.0),
                          uniform(rng, 0.0, 40.0)),
                  vehicle(1, Role::kTraffic, LaneGroup::kTraffic, uniform(rng, -200.0, 50.0),
                          uniform(rng, 0.0, 40.0)),
                  vehicle(2, Role::kTraffic, LaneGroup::kTraffic, uniform(rng, -200.0, 50.0),
                          uniform(rng, 0.0, 40.0))};
    const double out = shielded(shield, s, i);
    EXPECT_GE(out, lim.a_min_mps2);
    EXPECT_LE(out, lim.a_max_mps2);
  }
}

TEST(Shield, WithoutASafeActionTheFallbackDecides) {
  // two steps before the goal beside a car at its own speed: every action merges in violation
  Fixed inner;
  inner.a = 1.0;
  TrafficSnapshot s;
  s.vehicles = {vehicle(0, Role::kEgo, LaneGroup::kRamp, -5.0, 25.0),
                vehicle(1, Role::kTraffic, LaneGroup::kTraffic, -5.0, 25.0)};
  RssShield keep(inner, Limits{}, 300, RssParams{}, config::ShieldFallback::kKeep);
  EXPECT_EQ(shielded(keep, s), 1.0);
  EXPECT_EQ(keep.interventions(), 0);
  RssShield least(inner, Limits{}, 300, RssParams{}, config::ShieldFallback::kLeastViolating);
  const double a = shielded(least, s);
  EXPECT_NE(a, 1.0);
  EXPECT_EQ(least.interventions(), 1);
  EXPECT_GT(*predicted_merge_margin(s, s.vehicles[0], a, Limits{}, 300, RssParams{}),
            *predicted_merge_margin(s, s.vehicles[0], 1.0, Limits{}, 300, RssParams{}));
}

TEST(Shield, TrafficAndMergedVehiclesPassThrough) {
  Fixed inner;
  inner.a = 0.0;
  RssShield shield(inner, Limits{}, 300, RssParams{});
  TrafficSnapshot s;
  s.vehicles = {vehicle(0, Role::kEgo, LaneGroup::kTraffic, 1.0, 25.0),
                vehicle(1, Role::kTraffic, LaneGroup::kTraffic, -2.0, 25.0)};
  EXPECT_EQ(shielded(shield, s), 0.0);  // merged: violated, but past the shield's say
  EXPECT_EQ(shield.interventions(), 0);
}

}  // namespace
}  // namespace rampmerge::safety
