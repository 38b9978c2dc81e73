// The end-to-end test of the oracle: the `ideal` ego plays, in SUMO against constant traffic,
// the plan the oracle chose for each cell. Its episode must end exactly as the oracle says
// (outcome and step), so its collisions equal the ego_vs_constant table cell for cell.
#include <gtest/gtest.h>

#include "env/runner.hpp"
#include "evaluation/plan_policy.hpp"
#include "ideal/oracle.hpp"
#include "policy/policy.hpp"
#include "sumo_world.hpp"

namespace rampmerge::ideal {
namespace {

void expect_sumo_reproduces_the_table(const std::string& scene) {
  testing::SumoWorld world(testing::shipped_config(scene));
  const config::Config& c = world.config;
  Oracle oracle(c);
  evaluation::PlanPolicy plan;
  auto constant = policy::make_traffic_policy(config::TrafficPolicy::kConstant, c.scene.limits);
  env::Controllers controllers;
  controllers.merge = &plan;
  controllers.traffic = {constant.get(), nullptr, nullptr};
  env::EpisodeRunner runner;
  int unavoidable = 0, cells = 0;
  for (const auto& cell : scenario::test_grid(c.test)) {
    const CellSolution s = oracle.solve(cell);
    const Verdict& v = s.ego_vs_constant;
    plan.set(v.ego, v.front_merge);
    const auto sc = scenario::test_scenario(c, cell, config::TrafficPolicy::kConstant);
    const env::EpisodeStats st = runner.run(*world.env, sc, 1, controllers);
    const std::string where = scene + " gap " + std::to_string(cell.gap_m) + " L " +
                              std::to_string(cell.ramp_length_m) + " d " + std::to_string(cell.differential_m) +
                              ", plan " + v.ego.describe();
    // in the full scene a collision of the front merge vehicle also fails the cell
    const bool failed = st.outcome == reward::Outcome::kCollision ||
                        (scene == "full_scene" && st.outcome == reward::Outcome::kTrafficCollision);
    EXPECT_EQ(failed, v.unavoidable) << where;
    EXPECT_EQ(reward::to_string(st.outcome), reward::to_string(v.outcome)) << where;
    EXPECT_EQ(st.steps, v.steps) << where;
    unavoidable += v.unavoidable;
    ++cells;
  }
  EXPECT_EQ(cells, 648);
  EXPECT_GT(unavoidable, 0);  // both kinds of cell were exercised
}

TEST(IdealEgoInSumo, ReproducesTheThreeVehicleTable) { expect_sumo_reproduces_the_table("three_vehicle"); }

TEST(IdealEgoInSumo, ReproducesTheTwoVehicleTable) { expect_sumo_reproduces_the_table("two_vehicle"); }

// Both merge vehicles play the oracle's plans against a regenerating constant stream; this held
// only once the TIV rule got its tolerance (the stream settles exactly on the threshold).
TEST(IdealEgoInSumo, ReproducesTheFullSceneTable) { expect_sumo_reproduces_the_table("full_scene"); }

}  // namespace
}  // namespace rampmerge::ideal
