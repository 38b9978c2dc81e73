// `sumo` traffic with real SUMO (docs/model.md §4, "SUMO-driven traffic"): SUMO's own drivers
// take no command and brake behind a slow leader, see the ego only once it is in their lane, and on
// a two-lane highway change lanes when it merges close ahead; an episode with them depends on its
// seed alone.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "env/merge_env.hpp"
#include "env/runner.hpp"
#include "policy/policy.hpp"
#include "sumo_world.hpp"

namespace rampmerge::env {
namespace {

using config::TrafficPolicy;
using scenario::LaneGroup;
using scenario::Role;
using scenario::VehicleSpec;

// A shipped config whose traffic may be SUMO's (SUMO starts with its drivers only then).
config::Config sumo_config(const std::string& name, config::CarFollowModel model) {
  config::Config c = testing::shipped_config(name);
  c.test.traffic_policies = {TrafficPolicy::kConstant, TrafficPolicy::kSumo};
  c.traffic.sumo_car_follow_model = model;
  return c;
}

VehicleSpec vehicle(Role role, LaneGroup lane, double x, double v, TrafficPolicy p) {
  VehicleSpec s;
  s.role = role;
  s.lane = lane;
  s.x_m = x;
  s.speed_mps = v;
  s.policy = p;
  return s;
}

// The ego, then the given traffic (slots in that order).
scenario::Scenario scene(const VehicleSpec& ego, std::vector<VehicleSpec> traffic) {
  scenario::Scenario sc;
  sc.kind = config::SceneKind::kThreeVehicle;
  sc.vehicles.push_back(ego);
  for (auto& t : traffic) sc.vehicles.push_back(t);
  return sc;
}

// Every step's state of one slot, with no one asking anything of it (all accelerations 0).
struct Trace {
  std::vector<VehicleState> states;
  reward::Outcome outcome = reward::Outcome::kRunning;
  bool collided = false;
};
Trace run(MergeEnv& env, const scenario::Scenario& sc, int slot, int max_steps, uint64_t seed = 1) {
  env.reset(sc, seed);
  Trace t;
  t.states.push_back(*env.snapshot().find(slot));
  std::vector<double> accel(sc.vehicles.size(), 0.0);
  for (int i = 0; i < max_steps && !env.done(); ++i) {
    env.step(accel);
    t.collided = t.collided || !env.events().collisions.empty();
    if (const VehicleState* v = env.snapshot().find(slot)) t.states.push_back(*v);
  }
  t.outcome = env.outcome();
  return t;
}

// The ego waits far up the ramp (at rest); a commanded leader drives at 10 m/s, and SUMO's driver
// comes up behind it at 25 m/s. Nothing commands the driver, yet it slows down to its leader's
// speed without touching it.
void brakes_behind_a_slow_leader(config::CarFollowModel model) {
  testing::SumoWorld w(sumo_config("three_vehicle", model));
  const auto sc =
      scene(vehicle(Role::kEgo, LaneGroup::kRamp, -150.0, 0.0, TrafficPolicy::kConstant),
            {vehicle(Role::kTraffic, LaneGroup::kTraffic, -100.0, 25.0, TrafficPolicy::kSumo),
             vehicle(Role::kTraffic, LaneGroup::kTraffic, -40.0, 10.0, TrafficPolicy::kConstant)});
  MergeEnv& env = *w.env;
  const Trace t = run(env, sc, 1, 250);
  ASSERT_GT(t.states.size(), 200u);
  // the bridge refuses to command it
  EXPECT_THROW(w.bridge->command_speed(1, 20.0), SumoError);
  double min_accel = 0.0;
  for (size_t i = 1; i < t.states.size(); ++i) {
    min_accel = std::min(min_accel, (t.states[i].speed_mps - t.states[i - 1].speed_mps) / 0.1);
    EXPECT_EQ(t.states[i].lane, LaneGroup::kTraffic) << i;  // one lane: nowhere else to go
  }
  EXPECT_LT(min_accel, -1.0);         // it braked
  EXPECT_GE(min_accel, -5.0 - 1e-9);  // within the paper's action bounds
  EXPECT_NEAR(t.states.back().speed_mps, 10.0, 0.5);
  EXPECT_FALSE(t.collided);
  // the leader ran on at 10 m/s ahead of it
  const VehicleState* lead = env.snapshot().find(2);
  ASSERT_NE(lead, nullptr);
  EXPECT_GT(lead->x_m - lead->length_m, t.states.back().x_m);
}

TEST(SumoTraffic, KraussBrakesBehindASlowLeaderWithoutACommand) {
  brakes_behind_a_slow_leader(config::CarFollowModel::kKrauss);
}

TEST(SumoTraffic, IdmBrakesBehindASlowLeaderWithoutACommand) {
  brakes_behind_a_slow_leader(config::CarFollowModel::kIdm);
}

// The first five steps of SUMO's driver (`model`) 195 m behind a leader 15 m/s slower.
Trace far_behind_a_slow_leader(config::CarFollowModel model) {
  testing::SumoWorld w(sumo_config("three_vehicle", model));
  const auto sc =
      scene(vehicle(Role::kEgo, LaneGroup::kRamp, -150.0, 0.0, TrafficPolicy::kConstant),
            {vehicle(Role::kTraffic, LaneGroup::kTraffic, -100.0, 25.0, TrafficPolicy::kSumo),
             vehicle(Role::kTraffic, LaneGroup::kTraffic, 100.0, 10.0, TrafficPolicy::kConstant)});
  return run(*w.env, sc, 1, 5);
}

// traffic.sumo_car_follow_model reaches SUMO: there IDM's interaction term already slows the
// driver (about -0.5 m/s^2), where a Krauss driver holds its speed (its safe speed, with tau 1 s
// and b 5 m/s^2, is above 40 m/s there).
TEST(SumoTraffic, IdmSlowsEarlierThanKraussWouldOnTheSameApproach) {
  const Trace t = far_behind_a_slow_leader(config::CarFollowModel::kIdm);
  ASSERT_EQ(t.states.size(), 6u);
  EXPECT_LT(t.states.back().speed_mps, 25.0 - 1e-3);
}

TEST(SumoTraffic, KraussHoldsItsDesiredSpeedFarBehindASlowLeader) {
  const Trace t = far_behind_a_slow_leader(config::CarFollowModel::kKrauss);
  ASSERT_EQ(t.states.size(), 6u);
  for (const auto& s : t.states) EXPECT_EQ(s.speed_mps, 25.0);  // no dawdling either (sigma 0)
}

// The constructed merge: the ego on the ramp `ramp_m` before the goal, SUMO's driver beside and
// 5 m behind it (front to front), both at 25 m/s, the ego holding its speed. Its body meets the
// ego's only at the merge, touching (no overlap, so no collision).
scenario::Scenario close_merge(double ramp_m = 10.0) {
  return scene(
      vehicle(Role::kEgo, LaneGroup::kRamp, -ramp_m, 25.0, TrafficPolicy::kConstant),
      {vehicle(Role::kTraffic, LaneGroup::kTraffic, -ramp_m - 5.0, 25.0, TrafficPolicy::kSumo)});
}

// How SUMO's models see the merging ego: not while it is on the ramp (the ego, under lane-change
// mode 0, signals no wish to change), then as the leader in their lane. On taper_2lane LC2013
// moves over to the free lane beside in the step the ego merges (every `sumo` episode starts from
// the SUMO state of the bridge's start, SUMO's background traffic just entering far upstream),
// and so need not brake; merges after 0.4 s to 4 s on the ramp all do.
TEST(SumoTraffic, OnTaper2LaneItChangesLaneWhenTheEgoMergesCloseAheadOfIt) {
  testing::SumoWorld w(sumo_config("taper_2lane", config::CarFollowModel::kKrauss));
  MergeEnv& env = *w.env;
  env.set_post_merge_steps(20);  // run on after the merge to see the driver react
  int changed = 0;
  for (double ramp_m = 10.0; ramp_m <= 100.0; ramp_m += 10.0) {
    const auto sc = close_merge(ramp_m);
    env.reset(sc, 1);
    std::vector<double> accel(2, 0.0);
    int merge_step = -1;
    bool collided = false;
    double v_min = 25.0;
    LaneGroup lane_after_merge = LaneGroup::kTraffic;
    while (!env.done()) {
      env.step(accel);
      collided = collided || !env.events().collisions.empty();
      const VehicleState& t = *env.snapshot().find(1);
      if (merge_step < 0 && env.snapshot().find(0)->lane == LaneGroup::kTraffic) {
        merge_step = env.steps();
        lane_after_merge = t.lane;
        // in the merge step it either left for the lane beside, where x runs on, or stayed
        EXPECT_NEAR(t.x_m, -ramp_m - 5.0 + 25.0 * 0.1 * merge_step, 1e-9) << ramp_m;
      } else if (merge_step < 0) {
        // before the merge: no reaction to the ego on the ramp
        EXPECT_EQ(t.speed_mps, 25.0) << ramp_m << " m, step " << env.steps();
        EXPECT_EQ(t.lane, LaneGroup::kTraffic) << ramp_m << " m, step " << env.steps();
      } else {
        v_min = std::min(v_min, t.speed_mps);
      }
    }
    ASSERT_GT(merge_step, 0) << ramp_m;
    EXPECT_EQ(env.outcome(), reward::Outcome::kSuccess) << ramp_m;
    EXPECT_FALSE(collided) << ramp_m;
    EXPECT_EQ(lane_after_merge, LaneGroup::kOther) << ramp_m;
    changed += lane_after_merge == LaneGroup::kOther;
    EXPECT_EQ(v_min, 25.0) << ramp_m;  // beside the ego it need not brake
  }
  EXPECT_EQ(changed, 10);
}

// The same merge on the one-lane taper: nowhere to go, so it brakes behind the ego instead.
TEST(SumoTraffic, OnTheTaperItBrakesWhenTheEgoMergesCloseAheadOfIt) {
  testing::SumoWorld w(sumo_config("three_vehicle", config::CarFollowModel::kKrauss));
  MergeEnv& env = *w.env;
  env.set_post_merge_steps(20);  // run on after the merge to see the driver react
  const Trace t = run(env, close_merge(), 1, 40);
  EXPECT_EQ(t.outcome, reward::Outcome::kSuccess);
  EXPECT_FALSE(t.collided);
  ASSERT_GT(t.states.size(), 10u);
  EXPECT_EQ(t.states[2].speed_mps, 25.0);  // the ego merges in step 4: up to then, no reaction
  double v_min = 25.0;
  for (const auto& s : t.states) {
    EXPECT_EQ(s.lane, LaneGroup::kTraffic);
    v_min = std::min(v_min, s.speed_mps);
  }
  EXPECT_LT(v_min, 24.0);  // it fell back behind the ego, which held 25 m/s
}

// On a network with background traffic, every `sumo` episode starts from the SUMO state saved
// when the bridge was built: the same episode gives the same trajectory whatever ran before it.
TEST(SumoTraffic, AnEpisodeDependsOnItsSeedAloneNotOnWhatRanBefore) {
  testing::SumoWorld w(sumo_config("taper_2lane", config::CarFollowModel::kKrauss));
  MergeEnv& env = *w.env;
  const auto sc = scenario::test_scenario(w.config, {10.0, 60.0, 5.0}, TrafficPolicy::kSumo);
  const Trace first = run(env, sc, 1, 300, 7);
  // other episodes in between: commanded ones, which advance SUMO's time, and other `sumo` ones
  auto ego = policy::make_fixed_ego_policy("random", w.config.scene.limits);
  auto constant = policy::make_traffic_policy(TrafficPolicy::kConstant, w.config.scene.limits);
  const Controllers c{ego.get(), {constant.get(), nullptr, nullptr, nullptr}};
  EpisodeRunner runner;
  for (int i = 0; i < 3; ++i) {
    runner.run(env,
               scenario::test_scenario(w.config, {25.0, 100.0, -5.0}, TrafficPolicy::kConstant),
               uint64_t(i), c);
    run(env, scenario::test_scenario(w.config, {5.0, 30.0, 10.0}, TrafficPolicy::kSumo), 2, 300);
  }
  const Trace again = run(env, sc, 1, 300, 7);
  ASSERT_EQ(first.states.size(), again.states.size());
  for (size_t i = 0; i < first.states.size(); ++i) EXPECT_EQ(first.states[i], again.states[i]) << i;
  EXPECT_EQ(first.outcome, again.outcome);
}

// A `sumo` vehicle needs SUMO started with its drivers (env::make_world does it when the config
// asks for `sumo` traffic); without them the bridge refuses, naming what is missing.
TEST(SumoTraffic, ASessionWithoutSumosDriversRefusesASumoVehicle) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  try {
    w.env->reset(close_merge(), 1);
    FAIL() << "a `sumo` vehicle was placed without SUMO's drivers";
  } catch (const SumoError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("driver_car_follow_model"));
  }
}

}  // namespace
}  // namespace rampmerge::env
