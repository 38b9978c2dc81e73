// The fixed and rule-based policies on hand-built snapshots, the TIV rule's edge cases first.
#include "policy/policy.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"

namespace rampmerge::policy {
namespace {

using scenario::LaneGroup;
using scenario::Role;
using scenario::TrafficSnapshot;
using scenario::VehicleState;

const Limits kLim;

// The TIV rule (docs/model.md §4): brake while gap / speed < threshold, by more than 1e-6 m of gap.
TEST(TivRule, ExactlyAtTheThresholdDoesNotBrake) {
  // 0.8 s at 25 m/s is 20 m
  EXPECT_FALSE(tiv_rule_brakes(20.0, 25.0, 0.8));
  // rounding a hair below the threshold does not brake either (a stream settles exactly on it)
  EXPECT_FALSE(tiv_rule_brakes(20.0 - 1e-9, 25.0, 0.8));
}

TEST(TivRule, JustBelowTheThresholdBrakes) {
  EXPECT_TRUE(tiv_rule_brakes(20.0 - 2e-6, 25.0, 0.8));
  EXPECT_TRUE(tiv_rule_brakes(5.0, 25.0, 0.8));
  EXPECT_FALSE(tiv_rule_brakes(50.0, 25.0, 0.8));
}

TEST(TivRule, AZeroSpeedFollowerBrakesOnlyOnAnOverlap) {
  EXPECT_FALSE(tiv_rule_brakes(0.5, 0.0, 0.8));  // stopped, close, not touching
  EXPECT_FALSE(tiv_rule_brakes(0.0, 0.0, 0.8));  // touching
  EXPECT_TRUE(tiv_rule_brakes(-0.1, 0.0, 0.8));  // overlapping
}

VehicleState car(int slot, double x, double v) {
  return {slot, Role::kTraffic, LaneGroup::kTraffic, x, v, 5.0};
}

TEST(TivConstant, BrakesOnlyBehindACloseLeaderInItsOwnLane) {
  TrafficSnapshot snap;
  snap.vehicles = {car(1, -30.0, 25.0), car(2, 0.0, 25.0)};  // gap 25 m: TIV 1 s
  TivConstant p(kLim);
  scenario::VehicleSpec spec;
  spec.tiv_threshold_s = 0.8;
  observation::Observation none;
  Rng rng(1);
  EXPECT_EQ(p.act({none, snap, snap.vehicles[0], spec, 0}, rng), 0.0);
  spec.tiv_threshold_s = 1.2;  // now 25 m is too close
  EXPECT_EQ(p.act({none, snap, snap.vehicles[0], spec, 0}, rng), kLim.a_min_mps2);
  // the leader has no one ahead; a ramp vehicle beside it is not in its lane
  snap.vehicles.push_back({0, Role::kEgo, LaneGroup::kRamp, 3.0, 25.0, 5.0});
  EXPECT_EQ(p.act({none, snap, snap.vehicles[1], spec, 0}, rng), 0.0);
  EXPECT_EQ(p.name(), "constant");
}

TEST(Policies, FixedEgosAndTheRandomDraw) {
  TrafficSnapshot snap;
  snap.vehicles = {car(1, 0.0, 25.0)};
  scenario::VehicleSpec spec;
  observation::Observation none;
  Rng rng(2);
  const PolicyInput in{none, snap, snap.vehicles[0], spec, 0};
  EXPECT_EQ(make_fixed_ego_policy("constant", kLim)->act(in, rng), 0.0);
  EXPECT_EQ(make_fixed_ego_policy("accel", kLim)->act(in, rng), 4.0);
  EXPECT_EQ(make_fixed_ego_policy("brake", kLim)->act(in, rng), -5.0);
  // the random policy is random_accel: the same draws from the same engine
  auto random = make_fixed_ego_policy("random", kLim);
  Rng a(7), b(7);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 2000; ++i) {
    const double x = random->act(in, a);
    EXPECT_EQ(x, random_accel(b, kLim));
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  EXPECT_GE(lo, -5.0);
  EXPECT_LT(hi, 4.0);
  EXPECT_LT(lo, -4.9);  // it covers the range
  EXPECT_GT(hi, 3.9);
}

TEST(Policies, UnknownNamesAndReactiveTrafficAreConfigErrors) {
  try {
    make_fixed_ego_policy("sometimes", kLim);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("unknown ego policy 'sometimes'"));
  }
  EXPECT_THROW(make_traffic_policy(config::TrafficPolicy::kReactive, kLim), ConfigError);
  EXPECT_EQ(make_traffic_policy(config::TrafficPolicy::kRandom, kLim)->name(), "random");
}

}  // namespace
}  // namespace rampmerge::policy
