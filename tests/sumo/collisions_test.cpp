// Collisions in real SUMO: built scenes where the merge-point overlap must or must not happen,
// fault, and agreement of the bridge's in-lane collisions with SUMO's own getCollisions.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>

#include "env/runner.hpp"
#include "policy/policy.hpp"
#include "reward/events.hpp"
#include "sumo_world.hpp"

namespace rampmerge {
namespace {

using reward::CollisionKind;
using reward::Outcome;
using scenario::LaneGroup;
using scenario::Role;
using scenario::VehicleSpec;

VehicleSpec spec(Role role, double x, double v) {
  VehicleSpec s;
  s.role = role;
  s.lane = role == Role::kTraffic ? LaneGroup::kTraffic : LaneGroup::kRamp;
  s.x_m = x;
  s.speed_mps = v;
  return s;
}

using Pairs = std::set<std::pair<int, int>>;

// In-lane overlaps at the end of the last step, as the bridge sees them, and as SUMO reports them
// (collider = follower). Pairs are (follower, leader).
Pairs bridge_in_lane(const env::MergeEnv& e) {
  reward::StepEvents ev;
  reward::detect_events(e.snapshot(), e.snapshot(), e.config().scene.limits.dt_s,
                        e.config().scene.collision_tolerance_m, ev);
  Pairs p;
  for (const auto& c : ev.collisions) {
    p.insert({c.at_fault_slot, c.at_fault_slot == c.first_slot ? c.second_slot : c.first_slot});
  }
  return p;
}

Pairs sumo_in_lane(env::MergeEnv& e) {
  Pairs p;
  for (const auto& c : e.bridge().sumo_collisions()) p.insert({c.collider_slot, c.victim_slot});
  return p;
}

// SUMO ignores overlaps up to 1 mm (its NUMERICAL_EPS); the project's tolerance is 1e-6 m.
// True if some overlap of the snapshot falls between the two, where they may disagree.
bool in_sumo_blind_band(const env::MergeEnv& e) {
  reward::StepEvents ev;
  reward::detect_events(e.snapshot(), e.snapshot(), 0.1, 1e-6, ev);
  return std::any_of(ev.collisions.begin(), ev.collisions.end(),
                     [](const reward::Collision& c) { return c.overlap_m <= 1.5e-3; });
}

// Two-vehicle scene, both at constant 25 m/s; the ego's front starts 10 m before the goal and
// reaches it exactly at the end of step 4, when the traffic front is at `traffic_x0` + 10.
struct MergeRun {
  Outcome outcome;
  reward::StepEvents last;
  Pairs bridge_pairs, sumo_pairs;
  int steps;
};
MergeRun merge_with_traffic_at(double traffic_x0) {
  testing::SumoWorld w(testing::shipped_config("two_vehicle"));
  scenario::Scenario sc;
  sc.kind = config::SceneKind::kTwoVehicle;
  sc.vehicles = {spec(Role::kEgo, -10.0, 25.0), spec(Role::kTraffic, traffic_x0, 25.0)};
  w.env->reset(sc, 1);
  const std::vector<double> a = {0.0, 0.0};
  MergeRun r{};
  while (!w.env->done()) {
    w.env->step(a);
    r.bridge_pairs = bridge_in_lane(*w.env);
    r.sumo_pairs = sumo_in_lane(*w.env);
    EXPECT_EQ(r.bridge_pairs, r.sumo_pairs) << "step " << w.env->steps();
  }
  r.outcome = w.env->outcome();
  r.last = w.env->events();
  r.steps = w.env->steps();
  return r;
}

TEST(Collisions, BumpersJustTouchingAtTheMergeIsASuccess) {
  // traffic front exactly at the ego's rear bumper when the ego reaches the goal
  const MergeRun behind = merge_with_traffic_at(-15.0);
  EXPECT_EQ(behind.steps, 4);
  EXPECT_EQ(behind.outcome, Outcome::kSuccess);
  EXPECT_TRUE(behind.last.collisions.empty());
  // traffic rear bumper exactly at the ego's front
  const MergeRun ahead = merge_with_traffic_at(-5.0);
  EXPECT_EQ(ahead.outcome, Outcome::kSuccess);
}

TEST(Collisions, OneCentimetreOfOverlapAtTheMergeCollidesAndFaultGoesToTheFollower) {
  const MergeRun behind = merge_with_traffic_at(-14.99);
  EXPECT_EQ(behind.outcome, Outcome::kCollision);
  ASSERT_EQ(behind.last.collisions.size(), 1u);
  const auto& c = behind.last.collisions[0];
  EXPECT_EQ(c.kind, CollisionKind::kMergePoint);
  EXPECT_NEAR(c.overlap_m, 0.01, 1e-9);
  EXPECT_EQ(c.at_fault_slot, 1);  // the traffic vehicle follows
  // SUMO sees the same overlap after the lane change, with the traffic vehicle as collider
  EXPECT_EQ(behind.sumo_pairs, (Pairs{{1, 0}}));

  const MergeRun ahead = merge_with_traffic_at(-5.01);
  EXPECT_EQ(ahead.outcome, Outcome::kCollision);
  ASSERT_EQ(ahead.last.collisions.size(), 1u);
  EXPECT_EQ(ahead.last.collisions[0].at_fault_slot, 0);  // the ego follows
  EXPECT_EQ(ahead.sumo_pairs, (Pairs{{0, 1}}));
}

TEST(Collisions, ClearGapOrFullOverlapDecideTheMerge) {
  EXPECT_EQ(merge_with_traffic_at(-20.0).outcome, Outcome::kSuccess);
  EXPECT_EQ(merge_with_traffic_at(0.0).outcome, Outcome::kSuccess);
  const MergeRun side_by_side = merge_with_traffic_at(-10.0);
  EXPECT_EQ(side_by_side.outcome, Outcome::kCollision);
  EXPECT_NEAR(side_by_side.last.collisions.at(0).overlap_m, 5.0, 1e-9);
}

TEST(Collisions, MergePointOverlapThatClearsByTheEndOfTheStep) {
  // the ego (25 m/s) reaches the goal mid-step, at t = 0.05 s, while the faster traffic vehicle
  // ahead (35 m/s) still covers its front by 0.2 m; by the end of the step it has pulled 0.3 m
  // clear, so only the interpolated check sees the collision and SUMO reports none
  testing::SumoWorld w(testing::shipped_config("two_vehicle"));
  scenario::Scenario sc;
  sc.kind = config::SceneKind::kTwoVehicle;
  sc.vehicles = {spec(Role::kEgo, -1.25, 25.0), spec(Role::kTraffic, 3.05, 35.0)};
  w.env->reset(sc, 1);
  w.env->step(std::vector<double>{0.0, 0.0});
  ASSERT_TRUE(w.env->done());
  EXPECT_EQ(w.env->outcome(), Outcome::kCollision);
  ASSERT_EQ(w.env->events().merges.size(), 1u);
  EXPECT_NEAR(w.env->events().merges[0].time_in_step_s, 0.05, 1e-12);
  ASSERT_EQ(w.env->events().collisions.size(), 1u);
  const auto& c = w.env->events().collisions[0];
  EXPECT_EQ(c.kind, CollisionKind::kMergePoint);
  EXPECT_NEAR(c.overlap_m, 0.2, 1e-9);
  EXPECT_EQ(c.at_fault_slot, 0);
  EXPECT_TRUE(sumo_in_lane(*w.env).empty());
  EXPECT_TRUE(bridge_in_lane(*w.env).empty());
}

TEST(Collisions, InLaneCollisionsAgreeWithSumoOnRandomRuns) {
  auto c = testing::shipped_config("three_vehicle");
  c.seed = 21;
  c.sampling.traffic_policies = {config::TrafficPolicy::kConstant, config::TrafficPolicy::kRandom};
  testing::SumoWorld w(c);
  auto ego = policy::make_fixed_ego_policy("random", c.scene.limits);
  auto constant = policy::make_traffic_policy(config::TrafficPolicy::kConstant, c.scene.limits);
  auto random = policy::make_traffic_policy(config::TrafficPolicy::kRandom, c.scene.limits);
  struct Check : env::StepObserver {
    int steps = 0, collisions = 0, skipped = 0;
    void on_step(const env::MergeEnv& e, std::span<const double>) override {
      auto& env = const_cast<env::MergeEnv&>(e);
      ++steps;
      if (in_sumo_blind_band(env)) {
        ++skipped;
        return;
      }
      const Pairs ours = bridge_in_lane(env);
      collisions += int(ours.size());
      EXPECT_EQ(ours, sumo_in_lane(env)) << "at step " << e.steps() << " of " << e.snapshot();
    }
  } check;
  env::Controllers ctl;
  ctl.merge = ego.get();
  ctl.traffic = {constant.get(), random.get(), nullptr};
  env::EpisodeRunner runner;
  for (int i = 0; i < 400; ++i) {
    Rng draw(derive_seed(c.seed, "scenario", uint64_t(i)));
    runner.run(*w.env, scenario::sample_training_scenario(c, draw), uint64_t(i), ctl, &check);
  }
  EXPECT_GT(check.collisions, 20) << "the runs should contain in-lane collisions to compare";
  EXPECT_LT(check.skipped, check.steps / 100);
}

}  // namespace
}  // namespace rampmerge
