// No controller scores below the best achievable: on the full standard grid of every scene, every
// fixed ego, the `ideal` ego and the causal `cell_plan` and `replan` egos have no cell below any
// ideal table (docs/model.md §6 and §8: the tables, the bound and the test count exactly the
// same events, merge collisions). The `ideal` ego reaches the bound exactly against constant and
// random traffic; the causal egos only against constant traffic.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "agent/checkpoint.hpp"
#include "agent/ddpg_agent.hpp"
#include "evaluation/standard_test.hpp"
#include "observation/observation.hpp"
#include "report/test_report.hpp"
#include "scratch.hpp"
#include "sumo_world.hpp"
#include "traffic_checkpoint.hpp"
#include "training/trainer.hpp"

namespace rampmerge::evaluation {
namespace {

// An untrained traffic network, so that reactive traffic runs too (its behaviour is arbitrary,
// which is the point: the bound must hold against any traffic network).
std::filesystem::path traffic_checkpoint(const config::Config& c) {
  return testing::untrained_traffic_checkpoint(c, "rampmerge_bound");
}

struct Case {
  const char* scene;
  const char* ego;
};

void PrintTo(const Case& k, std::ostream* os) { *os << k.scene << "/" << k.ego; }

class NoEgoBelowTheBound : public ::testing::TestWithParam<Case> {};

TEST_P(NoEgoBelowTheBound, OnTheFullGrid) {
  const Case k = GetParam();
  config::Config c = testing::shipped_config(k.scene);
  c.test.random_episodes = 2;  // the property holds episode by episode; 2 keep the test short
  testing::SumoWorld world(c);
  StandardTest test(world.config, EgoSpec::parse(k.ego), traffic_checkpoint(world.config));
  ASSERT_EQ(test.policies().size(), 3u);
  std::vector<size_t> cells(test.grid().size());
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = i;
  EXPECT_EQ(cells.size(), 648u);

  EvalTable table = test.empty_table();
  assemble(table, {test.run(*world.env, cells)});
  const auto j = nlohmann::json::parse(report::summary_json(world.config, table));
  for (const char* t : {"cooperative", "ego_vs_constant", "ego_vs_random", "best_achievable"}) {
    EXPECT_EQ(j["ideal"][t]["below_ideal_cells"], 0) << k.scene << " " << k.ego << " " << t;
  }
  // every episode ends one way, and the front merge vehicle's share is part of the collisions
  const auto& tot = j["totals"];
  EXPECT_EQ(tot["collisions"].get<int64_t>() + tot["stalls"].get<int64_t>() +
                tot["traffic_collisions"].get<int64_t>() + tot["successes"].get<int64_t>(),
            tot["episodes"].get<int64_t>());
  EXPECT_LE(tot["front_collisions"].get<int64_t>(), tot["collisions"].get<int64_t>());
  if (std::string(k.scene) != "full_scene") {
    EXPECT_EQ(tot["front_collisions"], 0);
  }
  if (std::string(k.ego) == "ideal") {
    // the oracle's plans, played in SUMO, reach the bound exactly where it knows the traffic
    EXPECT_EQ(j["ideal"]["ego_vs_constant"]["excess"], 0) << k.scene;
    EXPECT_EQ(j["ideal"]["ego_vs_random"]["excess"], 0) << k.scene;
  }
  if (std::string(k.ego) == "cell_plan" || std::string(k.ego) == "replan") {
    // the causal references play the ideal plans against constant traffic
    EXPECT_EQ(j["ideal"]["ego_vs_constant"]["excess"], 0) << k.scene;
  }
  if (std::string(k.ego) == "cell_plan") {
    // and one plan per cell, chosen on other draws, stays above the clairvoyant bound
    EXPECT_GT(j["ideal"]["ego_vs_random"]["excess"], 0) << k.scene;
  }
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const char* scene : {"two_vehicle", "three_vehicle", "full_scene"}) {
    for (const char* ego : {"constant", "accel", "brake", "random", "ideal", "cell_plan"})
      out.push_back({scene, ego});
    // the closed-loop reference searches every 0.5 s: the small scenes only (the full scene's
    // long streams make its grid take minutes; IdealEgoInSumo samples it)
    if (std::string(scene) != "full_scene") out.push_back({scene, "replan"});
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(EveryScene, NoEgoBelowTheBound, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.scene) + "_" + i.param.ego;
                         });

}  // namespace
}  // namespace rampmerge::evaluation
