// The end-to-end test of the oracle: the `ideal` ego plays, in SUMO against constant traffic,
// the plan the oracle chose for each cell. Its episode must end exactly as the oracle says
// (outcome and step), so its collisions equal the ego_vs_constant table cell for cell.
#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "env/runner.hpp"
#include "evaluation/plan_policy.hpp"
#include "ideal/oracle.hpp"
#include "policy/policy.hpp"
#include "sumo_world.hpp"

namespace rampmerge::ideal {
namespace {

// A SUMO world in which the `ideal` ego (a PlanPolicy) drives against one traffic policy.
struct IdealEgoWorld {
  testing::SumoWorld world;
  Oracle oracle;
  evaluation::PlanPolicy plan;
  std::unique_ptr<policy::Policy> traffic;
  env::Controllers controllers;
  env::EpisodeRunner runner;

  IdealEgoWorld(config::Config c, config::TrafficPolicy p)
      : world(std::move(c)),
        oracle(world.config),
        traffic(policy::make_traffic_policy(p, world.config.scene.limits)) {
    controllers.merge = &plan;
    controllers.traffic = {p == config::TrafficPolicy::kConstant ? traffic.get() : nullptr,
                           p == config::TrafficPolicy::kRandom ? traffic.get() : nullptr, nullptr};
  }
  env::EpisodeStats run(const scenario::Scenario& sc, uint64_t seed) {
    return runner.run(*world.env, sc, seed, controllers);
  }
};

void expect_sumo_reproduces_the_table(const std::string& scene, config::Range ego_limits = {}) {
  config::Config config = testing::shipped_config(scene);
  config.test.ego_limits_mps2 = ego_limits;
  IdealEgoWorld w(std::move(config), config::TrafficPolicy::kConstant);
  w.world.env->set_in_test(true);  // the test's ego limits apply in the test
  const config::Config& c = w.world.config;
  int unavoidable = 0, cells = 0;
  for (const auto& cell : scenario::test_grid(c.test)) {
    const CellSolution s = w.oracle.solve(cell);
    const Verdict& v = s.ego_vs_constant;
    w.plan.set(v.ego, v.front_merge);
    const auto sc = scenario::test_scenario(c, cell, config::TrafficPolicy::kConstant);
    const env::EpisodeStats st = w.run(sc, 1);
    const std::string where = scene + " gap " + std::to_string(cell.gap_m) + " L " +
                              std::to_string(cell.ramp_length_m) + " d " +
                              std::to_string(cell.differential_m) + ", plan " + v.ego.describe();
    // a merge collision (in the full scene the front merge vehicle's too) is what fails a cell
    EXPECT_EQ(st.outcome == reward::Outcome::kCollision, v.unavoidable) << where;
    EXPECT_EQ(reward::to_string(st.outcome), reward::to_string(v.outcome)) << where;
    EXPECT_EQ(st.steps, v.steps) << where;
    unavoidable += v.unavoidable;
    ++cells;
  }
  EXPECT_EQ(cells, 648);
  EXPECT_GT(unavoidable, 0);  // both kinds of cell were exercised
}

// The bound against random traffic: knowing an episode's draws, the oracle picks the ego's best
// plan; played in SUMO against the same seed, the episode ends exactly as the oracle said. This
// checks the oracle's random drivers against SUMO's (the same draws in the same order) and that
// ego_vs_random's unavoidable episodes are collisions of a real controller, not of the search.
// With `replan`, the same for the closed-loop reference (Oracle::replan_episode): its decisions,
// played in SUMO, end every episode as the oracle said. Every `stride`-th cell of the grid.
void expect_sumo_reproduces_random_episodes(const std::string& scene, int episodes_per_cell,
                                            bool replan = false, size_t stride = 1) {
  IdealEgoWorld w(testing::shipped_config(scene), config::TrafficPolicy::kRandom);
  const config::Config& c = w.world.config;
  int unavoidable = 0, episodes = 0;
  const auto grid = scenario::test_grid(c.test);
  for (size_t i = 0; i < grid.size(); i += stride) {
    const auto& cell = grid[i];
    const auto sc = scenario::test_scenario(c, cell, config::TrafficPolicy::kRandom);
    for (int e = 0; e < episodes_per_cell; ++e) {
      const uint64_t seed = derive_seed(
          c.seed, replan ? "ideal_sumo_test/replan" : "ideal_sumo_test", i * 100 + size_t(e));
      const Verdict v =
          replan ? w.oracle.replan_episode(sc, seed) : w.oracle.solve_random_episode(sc, seed);
      w.plan.set(v.ego, v.front_merge);
      const env::EpisodeStats st = w.run(sc, seed);
      const std::string where = scene + " gap " + std::to_string(cell.gap_m) + " L " +
                                std::to_string(cell.ramp_length_m) + " d " +
                                std::to_string(cell.differential_m) + " seed " +
                                std::to_string(seed) + ", plan " + v.ego.describe();
      EXPECT_EQ(st.outcome == reward::Outcome::kCollision, v.unavoidable) << where;
      EXPECT_EQ(reward::to_string(st.outcome), reward::to_string(v.outcome)) << where;
      EXPECT_EQ(st.steps, v.steps) << where;
      unavoidable += v.unavoidable;
      ++episodes;
    }
  }
  EXPECT_GT(unavoidable, 0);
  EXPECT_LT(unavoidable, replan ? episodes : episodes / 4);
}

// The causal reference against random traffic (Oracle::best_shared_plan): one plan per cell,
// played in SUMO against each episode it was chosen on, collides exactly as often as the oracle
// counted. Every `stride`-th cell of the grid.
void expect_sumo_reproduces_shared_plans(const std::string& scene, size_t stride, int episodes) {
  IdealEgoWorld w(testing::shipped_config(scene), config::TrafficPolicy::kRandom);
  const config::Config& c = w.world.config;
  int collisions = 0, above_clairvoyant = 0;
  const auto grid = scenario::test_grid(c.test);
  for (size_t i = 0; i < grid.size(); i += stride) {
    const auto& cell = grid[i];
    const auto sc = scenario::test_scenario(c, cell, config::TrafficPolicy::kRandom);
    std::vector<uint64_t> seeds;
    for (int e = 0; e < episodes; ++e)
      seeds.push_back(derive_seed(c.seed, "ideal_sumo_test/shared", i * 100 + size_t(e)));
    const SharedPlan p = w.oracle.best_shared_plan(sc, seeds);
    w.plan.set(p.ego, p.front_merge);
    int k = 0;
    for (uint64_t seed : seeds) k += w.run(sc, seed).outcome == reward::Outcome::kCollision;
    EXPECT_EQ(k, p.collisions) << scene << " gap " << cell.gap_m << " L " << cell.ramp_length_m
                               << " d " << cell.differential_m << ", plan " << p.ego.describe();
    collisions += k;
    above_clairvoyant += p.collisions > p.unavoidable;
  }
  EXPECT_GT(collisions, 0);
  EXPECT_GT(above_clairvoyant, 0);  // cells where one plan cannot serve every draw
}

TEST(IdealEgoInSumo, ReproducesThreeVehicleSharedPlans) {
  expect_sumo_reproduces_shared_plans("three_vehicle", 1, 4);
}

TEST(IdealEgoInSumo, ReproducesFullSceneSharedPlans) {
  expect_sumo_reproduces_shared_plans("full_scene", 5, 3);
}

TEST(IdealEgoInSumo, ReproducesThreeVehicleReplannedEpisodes) {
  expect_sumo_reproduces_random_episodes("three_vehicle", 2, true);
}

TEST(IdealEgoInSumo, ReproducesFullSceneReplannedEpisodes) {
  expect_sumo_reproduces_random_episodes("full_scene", 1, true, 9);
}

TEST(IdealEgoInSumo, ReproducesTheThreeVehicleTable) {
  expect_sumo_reproduces_the_table("three_vehicle");
}

TEST(IdealEgoInSumo, ReproducesTheTwoVehicleTable) {
  expect_sumo_reproduces_the_table("two_vehicle");
}

// An under-powered ego: the oracle plans within test.ego_limits_mps2 and SUMO, clipping the
// ego's commands to them, ends every cell as the oracle says.
TEST(IdealEgoInSumo, ReproducesTheThreeVehicleTableForAnUnderPoweredEgo) {
  expect_sumo_reproduces_the_table("three_vehicle", config::Range{-3.0, 2.0});
}

// Both merge vehicles play the oracle's plans against a regenerating constant stream; this held
// only once the TIV rule got its tolerance (the stream settles exactly on the threshold).
TEST(IdealEgoInSumo, ReproducesTheFullSceneTable) {
  expect_sumo_reproduces_the_table("full_scene");
}

TEST(IdealEgoInSumo, ReproducesThreeVehicleRandomEpisodes) {
  expect_sumo_reproduces_random_episodes("three_vehicle", 3);
}

TEST(IdealEgoInSumo, ReproducesTwoVehicleRandomEpisodes) {
  expect_sumo_reproduces_random_episodes("two_vehicle", 3);
}

// Random streams regenerate too: every new vehicle draws from the same episode RNG.
TEST(IdealEgoInSumo, ReproducesFullSceneRandomEpisodes) {
  expect_sumo_reproduces_random_episodes("full_scene", 1);
}

}  // namespace
}  // namespace rampmerge::ideal
