// The environment with real SUMO: an episode's steps and end, the controllers' randomness kept
// apart from the traffic's, simulate()'s determinism, and refusals.
#include "env/merge_env.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "env/runner.hpp"
#include "env/simulation.hpp"
#include "policy/policy.hpp"
#include "sumo_world.hpp"

namespace rampmerge::env {
namespace {

scenario::Scenario three_vehicle(const config::Config& c, config::TrafficPolicy p) {
  return scenario::test_scenario(c, {15.0, 60.0, 0.0}, p);
}

TEST(MergeEnv, StepsUntilTheEgoMergesAndReportsWhatItApplied) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  MergeEnv& env = *w.env;
  env.reset(three_vehicle(w.config, config::TrafficPolicy::kConstant), 1);
  EXPECT_EQ(env.steps(), 0);
  EXPECT_EQ(env.num_slots(), 3);
  EXPECT_FALSE(env.done());
  std::vector<double> accel{9.0, 0.0, 0.0};  // the ego asks for more than it may
  env.step(accel);
  EXPECT_EQ(env.applied_accel(MergeEnv::kEgoSlot), 4.0);
  EXPECT_EQ(env.steps(), 1);
  EXPECT_NEAR(env.snapshot().vehicles[0].x_m - env.previous().vehicles[0].x_m,
              0.5 * (25.0 + 25.4) * 0.1, 1e-9);
  while (!env.done()) env.step(accel);
  EXPECT_NE(env.outcome(),
            reward::Outcome::kStall);  // at +4 the ego crosses a 60 m ramp in about 2 s
  EXPECT_LT(env.steps(), 30);
  EXPECT_EQ(env.snapshot().vehicles[0].lane, scenario::LaneGroup::kTraffic);
}

// A random ego draws from an RNG of its own: random traffic does the same whatever the ego does,
// which is what lets the standard test's per-episode bound replay the traffic.
TEST(MergeEnv, RandomTrafficDoesNotDependOnTheMergeController) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  auto random = policy::make_traffic_policy(config::TrafficPolicy::kRandom, w.config.scene.limits);
  auto constant =
      policy::make_traffic_policy(config::TrafficPolicy::kConstant, w.config.scene.limits);
  const auto sc =
      scenario::test_scenario(w.config, {50.0, 150.0, 0.0}, config::TrafficPolicy::kRandom);
  std::vector<std::vector<double>> traffic_x;
  for (const char* ego_name : {"brake", "random"}) {
    auto ego = policy::make_fixed_ego_policy(ego_name, w.config.scene.limits);
    const Controllers c{ego.get(), {constant.get(), random.get(), nullptr}};
    struct Trace : StepObserver {
      std::vector<double> x;
      void on_step(const MergeEnv& e, std::span<const double>) override {
        for (const auto& v : e.snapshot().vehicles) {
          if (v.role == scenario::Role::kTraffic) x.push_back(v.x_m);
        }
      }
    } trace;
    EpisodeRunner runner;
    runner.run(*w.env, sc, 42, c, &trace);
    traffic_x.push_back(trace.x);
  }
  const size_t n = std::min(traffic_x[0].size(), traffic_x[1].size());
  ASSERT_GT(n, 20u);
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(traffic_x[0][i], traffic_x[1][i]) << i;
}

TEST(Simulate, TheSameSeedGivesTheSameTally) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  w.config.sampling.traffic_policies = {config::TrafficPolicy::kConstant,
                                        config::TrafficPolicy::kRandom};
  auto ego = policy::make_fixed_ego_policy("random", w.config.scene.limits);
  auto constant =
      policy::make_traffic_policy(config::TrafficPolicy::kConstant, w.config.scene.limits);
  auto random = policy::make_traffic_policy(config::TrafficPolicy::kRandom, w.config.scene.limits);
  const Controllers c{ego.get(), {constant.get(), random.get(), nullptr}};
  int calls = 0;
  const SimulationTally a = simulate(*w.env, w.config, c, 40, {}, [&](const SimulationTally& t) {
    ++calls;
    EXPECT_EQ(t.episodes, calls);
  });
  const SimulationTally b = simulate(*w.env, w.config, c, 40);
  EXPECT_EQ(calls, 40);
  EXPECT_EQ(a.outcomes, b.outcomes);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.ego_return, b.ego_return);
  int64_t total = 0;
  for (auto n : a.outcomes) total += n;
  EXPECT_EQ(total, 40);
  EXPECT_EQ(a.count(reward::Outcome::kRunning), 0);
}

TEST(EpisodeRunner, RefusesTrafficWithoutAController) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  auto ego = policy::make_fixed_ego_policy("constant", w.config.scene.limits);
  const Controllers c{ego.get(), {nullptr, nullptr, nullptr}};
  EpisodeRunner runner;
  try {
    runner.run(*w.env, three_vehicle(w.config, config::TrafficPolicy::kReactive), 1, c);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("traffic policy 'reactive' has no controller"));
  }
}

// The post-merge horizon (test.post_merge_s): a close merge in front of a car that keeps
// accelerating at +4 m/s^2 is a success at the merge, and a rear-end within 2 s after it is a
// post-merge collision; without the horizon the episode ends at the merge.
TEST(MergeEnv, PostMergeHorizonCountsARearEndAfterTheMerge) {
  testing::SumoWorld w(testing::shipped_config("two_vehicle"));
  const Limits& lim = w.config.scene.limits;
  // the ego 10 m before the goal at 25 m/s merges after 0.4 s; the traffic car starts 8 m further
  // back (d = 8) and covers 10.32 m in that time, ending 2.68 m behind the ego's rear
  scenario::VehicleDraws draws;
  Rng unused(0);
  const auto sc = scenario::build_scenario(config::SceneKind::kTwoVehicle, 10.0, 8.0, 0.0, 0.0, 0.0,
                                           draws, unused);
  auto ego = policy::make_fixed_ego_policy("constant", lim);
  policy::FixedAccel pushy("pushy", lim.a_max_mps2);
  const Controllers c{ego.get(), {&pushy, nullptr, nullptr}};
  EpisodeRunner runner;

  const EpisodeStats at_merge = runner.run(*w.env, sc, 1, c);
  EXPECT_EQ(at_merge.outcome, Outcome::kSuccess);
  EXPECT_FALSE(at_merge.post_merge_collision);
  EXPECT_TRUE(at_merge.safety.merged);
  EXPECT_TRUE(at_merge.safety.violated_at_merge);  // 2.68 m is far inside RSS's distance

  w.env->set_post_merge_steps(20);  // 2 s
  const EpisodeStats horizon = runner.run(*w.env, sc, 1, c);
  EXPECT_EQ(horizon.outcome, Outcome::kSuccess);
  EXPECT_TRUE(horizon.post_merge_collision);
  EXPECT_EQ(horizon.steps, at_merge.steps);   // the tallies end at the merge
  EXPECT_GT(w.env->steps(), at_merge.steps);  // the episode ran on, and ended early
  EXPECT_LT(w.env->steps(), at_merge.steps + 20);
  EXPECT_GT(horizon.safety.violation_time_s, 0.1);

  // a traffic car that keeps its speed never closes the gap: the horizon runs out in full
  policy::FixedAccel steady("steady", 0.0);
  const Controllers calm{ego.get(), {&steady, nullptr, nullptr}};
  const EpisodeStats quiet = runner.run(*w.env, sc, 1, calm);
  EXPECT_EQ(quiet.outcome, Outcome::kSuccess);
  EXPECT_FALSE(quiet.post_merge_collision);
  EXPECT_EQ(w.env->steps(), at_merge.steps + 20);
}

// An under-powered ego (test.ego_limits_mps2, the paper's Future Work): in test its commanded
// acceleration is clipped to the narrower limits, and SUMO moves it at them; in training it has
// the full limits.
TEST(MergeEnv, AnUnderPoweredEgoAcceleratesAtItsNarrowerLimitInTest) {
  config::Config cfg = testing::shipped_config("three_vehicle");
  cfg.test.ego_limits_mps2 = {-3.0, 2.0};
  testing::SumoWorld w(cfg);
  MergeEnv& env = *w.env;
  const auto sc = three_vehicle(w.config, config::TrafficPolicy::kConstant);
  auto ego_speed = [&] { return env.snapshot().find(MergeEnv::kEgoSlot)->speed_mps; };

  // in training: the full +4 m/s^2
  env.reset(sc, 1);
  std::vector<double> accel{4.0, 0.0, 0.0};  // the ego asks for the training a_max
  env.step(accel);
  EXPECT_EQ(env.applied_accel(MergeEnv::kEgoSlot), 4.0);
  EXPECT_NEAR(ego_speed(), 25.4, 1e-9);

  // in test: +2 m/s^2, step after step, as SUMO reports it; the traffic keeps its own limits
  env.set_in_test(true);
  env.reset(sc, 1);
  accel = {4.0, 4.0, 0.0};
  for (int k = 1; k <= 5; ++k) {
    env.step(accel);
    EXPECT_EQ(env.applied_accel(MergeEnv::kEgoSlot), 2.0);
    EXPECT_NEAR(ego_speed(), 25.0 + 0.2 * k, 1e-9) << "step " << k;
    EXPECT_EQ(env.applied_accel(1), 4.0);
  }
  // and braking at -3 m/s^2 where it asks for -5
  accel = {-5.0, 0.0, 0.0};
  env.step(accel);
  EXPECT_EQ(env.applied_accel(MergeEnv::kEgoSlot), -3.0);
  EXPECT_NEAR(ego_speed(), 26.0 - 0.3, 1e-9);
  // an action inside the narrower limits passes unchanged
  accel = {1.5, 0.0, 0.0};
  env.step(accel);
  EXPECT_EQ(env.applied_accel(MergeEnv::kEgoSlot), 1.5);
}

// Sensor noise (observation.noise_*): drawn from an engine seeded by the episode seed, the step
// and the slot, so a reading repeats when asked again and with the seed; in test only with
// observation.noise_in_test.
TEST(MergeEnv, SensorNoiseFollowsTheEpisodeSeedAndStaysOutOfTheTestUnlessAsked) {
  config::Config cfg = testing::shipped_config("three_vehicle");
  cfg.observation.noise_gap_m = 1.0;
  cfg.observation.noise_speed_mps = 0.5;
  testing::SumoWorld w(cfg);
  MergeEnv& env = *w.env;
  const auto sc = three_vehicle(w.config, config::TrafficPolicy::kConstant);
  auto ego = [&] { return *env.snapshot().find(MergeEnv::kEgoSlot); };
  auto clean = [&] {
    return observation::observe_merge(w.config.scene.kind, env.snapshot(), ego());
  };
  const std::vector<double> accel{1.0, 0.0, 0.0};

  // the readings of an episode's first steps, seed 1
  auto readings = [&](uint64_t seed) {
    env.reset(sc, seed);
    std::vector<observation::Observation> r{env.observe(ego())};
    for (int k = 0; k < 3; ++k) {
      env.step(accel);
      r.push_back(env.observe(ego()));
      EXPECT_EQ(env.observe(ego()), r.back());  // asked again: the same reading
      EXPECT_NE(r.back().raw, clean().raw);
    }
    return r;
  };
  const auto first = readings(1);
  EXPECT_EQ(readings(1), first);
  EXPECT_NE(readings(2), first);
  EXPECT_NE(first[1].raw, first[2].raw);  // a new draw each step

  // the standard test sees the true state, unless noise_in_test
  env.set_in_test(true);
  env.reset(sc, 1);
  EXPECT_EQ(env.observe(ego()), clean());
  w.config.observation.noise_in_test = true;  // the env reads the world's config
  EXPECT_EQ(env.observe(ego()), first[0]);
}

// The previous action in the state (observation.include_previous_action): after reset it reads 0;
// after a step in SUMO it is what the step rule applied (the ego's clipped +9), scaled by the
// action bounds, on both networks' states; a vehicle's own command gets no sensor noise.
TEST(MergeEnv, ThePreviousActionIsWhatTheLastStepApplied) {
  config::Config cfg = testing::shipped_config("three_vehicle");
  cfg.observation.include_previous_action = config::PreviousAction::kBoth;
  cfg.observation.noise_gap_m = 1.0;
  cfg.observation.noise_speed_mps = 1.0;
  testing::SumoWorld w(cfg);
  MergeEnv& env = *w.env;
  env.reset(three_vehicle(w.config, config::TrafficPolicy::kConstant), 1);
  auto obs = [&](int slot) { return env.observe(*env.snapshot().find(slot)); };
  auto scaled = [](double a) { return float((a + 5.0) / 9.0 * 2.0 - 1.0); };  // on [-5, 4]
  ASSERT_EQ(obs(MergeEnv::kEgoSlot).size, 7);
  ASSERT_EQ(obs(1).size, 6);
  for (int slot = 0; slot < 3; ++slot) {
    const auto o = obs(slot);
    EXPECT_EQ(o.raw[size_t(o.size - 1)], 0.0) << slot;
    EXPECT_FLOAT_EQ(o.scaled[size_t(o.size - 1)], scaled(0.0)) << slot;
  }
  std::vector<double> accel{9.0, -2.0, 0.5};
  env.step(accel);
  const double ego_speed = env.snapshot().find(MergeEnv::kEgoSlot)->speed_mps;
  EXPECT_NEAR(ego_speed, 25.4, 1e-9);  // SUMO moved it at the clipped +4
  const std::vector<double> applied{4.0, -2.0, 0.5};
  for (int slot = 0; slot < 3; ++slot) {
    const auto o = obs(slot);
    EXPECT_EQ(env.applied_accel(slot), applied[size_t(slot)]);
    EXPECT_EQ(o.raw[size_t(o.size - 1)], applied[size_t(slot)]) << slot;
    EXPECT_FLOAT_EQ(o.scaled[size_t(o.size - 1)], scaled(applied[size_t(slot)])) << slot;
  }
  EXPECT_EQ(obs(MergeEnv::kEgoSlot).scaled[6], 1.0f);
  // the Table-1 part is the noisy observation it would be without the previous action
  auto table1 = w.config;
  table1.observation.include_previous_action = config::PreviousAction::kNone;
  w.config = table1;  // the env reads the world's config
  const auto plain = obs(MergeEnv::kEgoSlot);
  ASSERT_EQ(plain.size, 6);
  w.config.observation.include_previous_action = config::PreviousAction::kBoth;
  const auto with = obs(MergeEnv::kEgoSlot);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(with.raw[size_t(i)], plain.raw[size_t(i)]) << i;

  // merge only: the traffic states stay Table 1's
  w.config.observation.include_previous_action = config::PreviousAction::kMerge;
  EXPECT_EQ(obs(MergeEnv::kEgoSlot).size, 7);
  EXPECT_EQ(obs(1).size, 5);
}

// Domain randomization of the ego's limits (sampling.ego_a_min_mps2 / ego_a_max_mps2): each
// training reset draws them from the episode seed, within their ranges; the step rule clips the
// ego's command to them and SUMO moves it so; the standard test keeps its own limits.
TEST(MergeEnv, DrawnEgoLimitsClipTheEgoInTrainingEpisodes) {
  config::Config cfg = testing::shipped_config("three_vehicle");
  cfg.sampling.ego_a_min_mps2 = {-4.0, -2.0};
  cfg.sampling.ego_a_max_mps2 = {1.0, 3.0};
  testing::SumoWorld w(cfg);
  MergeEnv& env = *w.env;
  const auto sc = three_vehicle(w.config, config::TrafficPolicy::kConstant);
  auto ego_speed = [&] { return env.snapshot().find(MergeEnv::kEgoSlot)->speed_mps; };

  std::vector<Limits> drawn;
  for (uint64_t seed : {1, 2, 3}) {
    env.reset(sc, seed);
    ASSERT_NE(env.ego_limits(), nullptr);
    const Limits lim = *env.ego_limits();
    drawn.push_back(lim);
    EXPECT_GE(lim.a_min_mps2, -4.0);
    EXPECT_LE(lim.a_min_mps2, -2.0);
    EXPECT_GE(lim.a_max_mps2, 1.0);
    EXPECT_LE(lim.a_max_mps2, 3.0);
    EXPECT_EQ(lim.dt_s, w.config.scene.limits.dt_s);
    EXPECT_EQ(lim.v_max_mps, w.config.scene.limits.v_max_mps);
    // asked for +4: it gets its drawn a_max, the traffic the scene's +4
    std::vector<double> accel{4.0, 4.0, 0.0};
    env.step(accel);
    EXPECT_EQ(env.applied_accel(MergeEnv::kEgoSlot), lim.a_max_mps2);
    EXPECT_EQ(env.applied_accel(1), 4.0);
    EXPECT_NEAR(ego_speed(), 25.0 + lim.a_max_mps2 * 0.1, 1e-9);
    // asked for -5: its drawn a_min
    const double v = ego_speed();
    accel = {-5.0, 0.0, 0.0};
    env.step(accel);
    EXPECT_EQ(env.applied_accel(MergeEnv::kEgoSlot), lim.a_min_mps2);
    EXPECT_NEAR(ego_speed(), v + lim.a_min_mps2 * 0.1, 1e-9);
  }
  EXPECT_NE(drawn[0], drawn[1]);
  EXPECT_NE(drawn[1], drawn[2]);
  // the same seed draws the same limits
  env.reset(sc, 2);
  EXPECT_EQ(*env.ego_limits(), drawn[1]);
  // and they are the pure draw from derive_seed(seed, "ego_limits")
  Rng rng(derive_seed(2, "ego_limits"));
  EXPECT_EQ(scenario::sample_ego_limits(w.config, rng), drawn[1]);

  // the standard test: no drawn limits (test.ego_limits_mps2 is off here)
  env.set_in_test(true);
  env.reset(sc, 2);
  EXPECT_EQ(env.ego_limits(), nullptr);
  std::vector<double> accel{4.0, 0.0, 0.0};
  env.step(accel);
  EXPECT_EQ(env.applied_accel(MergeEnv::kEgoSlot), 4.0);
}

}  // namespace
}  // namespace rampmerge::env
