// The standard test's runner on small grids in real SUMO, and its refusals before SUMO starts.
#include "evaluation/standard_test.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "evaluation/network_policy.hpp"
#include "sumo_world.hpp"

namespace rampmerge::evaluation {
namespace {

config::Config small(const std::string& scene) {
  config::Config c = testing::shipped_config(scene);
  c.test.gaps_m = {5, 25};
  c.test.ramp_lengths_m = {10, 30};
  c.test.differentials_m = {-10, 0, 10};
  c.test.random_episodes = 2;
  return c;
}

TEST(StandardTest, RefusesAnEmptyGrid) {
  config::Config c = small("three_vehicle");
  c.test.differentials_m.clear();  // the config file refuses this too; the runner must as well
  try {
    StandardTest t(c, EgoSpec::parse("constant"), std::nullopt);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("grid is empty")) << e.what();
  }
}

TEST(StandardTest, MissingCheckpointsFailNamingTheFile) {
  const config::Config c = small("three_vehicle");
  const std::string missing = "/nonexistent/rampmerge/ckpt_1.ckpt";
  for (int which = 0; which < 2; ++which) {
    try {
      if (which == 0) {
        StandardTest t(c, EgoSpec::parse("checkpoint:" + missing), std::nullopt);
      } else {
        StandardTest t(c, EgoSpec::parse("constant"), std::filesystem::path(missing));
      }
      FAIL();
    } catch (const CheckpointError& e) {
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr(missing)) << e.what();
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("no such file")) << e.what();
    }
  }
  EXPECT_THROW(load_network_policy(missing, Network::kTraffic, c), CheckpointError);
}

TEST(StandardTest, ReactiveIsSkippedWithAFixedEgoAndNoTrafficNetwork) {
  const config::Config c = small("three_vehicle");
  StandardTest t(c, EgoSpec::parse("accel"), std::nullopt);
  EXPECT_EQ(t.policies(),
            (std::vector<TrafficPolicy>{TrafficPolicy::kConstant, TrafficPolicy::kRandom}));
  ASSERT_EQ(t.skipped().size(), 1u);
  EXPECT_EQ(t.skipped()[0].policy, TrafficPolicy::kReactive);
  EXPECT_THAT(t.skipped()[0].reason, ::testing::HasSubstr("--traffic-checkpoint"));
}

TEST(StandardTest, RunsEveryCellUnderEachPolicyWithTheIdealVerdicts) {
  testing::SumoWorld world(small("three_vehicle"));
  StandardTest t(world.config, EgoSpec::parse("ideal"), std::nullopt);
  std::vector<size_t> cells(t.grid().size());
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = i;
  int calls = 0;
  const ShardResults r = t.run(*world.env, cells, [&] { ++calls; });
  EXPECT_EQ(calls, int(cells.size()));
  ASSERT_EQ(r.rows.size(), cells.size() * 2);
  ASSERT_EQ(r.ideal.size(), cells.size());
  for (const CellStats& s : r.rows) {
    EXPECT_EQ(s.episodes, s.policy == TrafficPolicy::kRandom ? 2 : 1);
    EXPECT_EQ(s.collisions + s.stalls + s.traffic_collisions + s.successes, s.episodes);
    if (s.policy == TrafficPolicy::kConstant) {
      // the ideal ego collides against constant traffic exactly where the table says it must
      EXPECT_EQ(s.collisions == 1, r.ideal[size_t(s.cell)].ego_vs_constant) << "cell " << s.cell;
    } else {
      // and against random traffic in exactly the episodes no plan survives
      EXPECT_EQ(s.collisions, r.ideal[size_t(s.cell)].ego_vs_random) << "cell " << s.cell;
    }
  }
  // the same cells in another order, in the same SUMO, give the same rows
  std::vector<size_t> rev(cells.rbegin(), cells.rend());
  ShardResults again = t.run(*world.env, rev);
  std::reverse(again.ideal.begin(), again.ideal.end());
  EXPECT_EQ(again.ideal, r.ideal);
  for (size_t i = 0; i < cells.size(); ++i) {
    for (size_t p = 0; p < 2; ++p)
      EXPECT_EQ(again.rows[(cells.size() - 1 - i) * 2 + p], r.rows[i * 2 + p]);
  }
}

}  // namespace
}  // namespace rampmerge::evaluation
