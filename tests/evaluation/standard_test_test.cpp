// The standard test's runner on small grids in real SUMO, and its refusals before SUMO starts.
#include "evaluation/standard_test.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "evaluation/network_policy.hpp"
#include "sumo_world.hpp"
#include "traffic_checkpoint.hpp"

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

// Issue 18 items 4 and 5: a speed axis and mixed traffic. The speed-25 cells of a two-speed grid
// are the one-speed test's, row for row (every speed replays the same seeds); every cell runs the
// policies, then the mixes; the ideal ego reaches each mix's bound exactly where the per-episode
// search covers it, and no row of a reactive mix is below the cooperative table.
TEST(StandardTest, ASpeedAxisAndMixesRunBesideThePapersRows) {
  config::Config c = small("three_vehicle");
  c.test.speeds_mps = {25.0, 20.0};
  c.test.traffic_mixes = {*config::parse_mix("constant+random"),
                          *config::parse_mix("reactive+constant")};
  testing::SumoWorld world(c);
  // an untrained traffic network, so that the reactive mix runs
  const auto ckpt = testing::untrained_traffic_checkpoint(c, "rampmerge_standard_test");
  StandardTest t(world.config, EgoSpec::parse("ideal"), ckpt);
  const size_t per_speed = 2 * 2 * 3;
  ASSERT_EQ(t.grid().size(), 2 * per_speed);
  ASSERT_EQ(t.mixes().size(), 2u);
  std::vector<size_t> cells(t.grid().size());
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = i;
  const ShardResults r = t.run(*world.env, cells);
  const size_t per_cell = 3 + 2;
  ASSERT_EQ(r.rows.size(), cells.size() * per_cell);
  for (size_t c0 = 0; c0 < cells.size(); ++c0) {
    const CellIdeal& ideal = r.ideal[c0];
    ASSERT_EQ(ideal.mix_bound.size(), 2u);
    for (size_t p = 0; p < per_cell; ++p) {
      const CellStats& s = r.rows[c0 * per_cell + p];
      EXPECT_EQ(s.cell, int64_t(c0));
      EXPECT_EQ(s.mix, p < 3 ? -1 : int(p - 3));
      EXPECT_EQ(s.collisions + s.stalls + s.traffic_collisions + s.successes, s.episodes);
    }
    const CellStats& mixed = r.rows[c0 * per_cell + 3];
    const CellStats& reactive_mix = r.rows[c0 * per_cell + 4];
    EXPECT_EQ(mixed.episodes, 2);  // holds random traffic: random_episodes
    EXPECT_EQ(reactive_mix.episodes, 1);
    EXPECT_EQ(mixed.collisions, ideal.mix_bound[0]) << "cell " << c0;
    EXPECT_EQ(ideal.mix_bound[1], ideal.cooperative ? 1 : 0);
    EXPECT_GE(reactive_mix.collisions, ideal.mix_bound[1]) << "cell " << c0;
  }

  // the one-speed test at 25 m/s: the same rows and verdicts as the first speed's cells
  config::Config one = world.config;
  one.test.speeds_mps = {25.0};
  StandardTest t1(one, EgoSpec::parse("ideal"), ckpt);
  ASSERT_EQ(t1.grid().size(), per_speed);
  std::vector<size_t> first(per_speed);
  for (size_t i = 0; i < per_speed; ++i) first[i] = i;
  const ShardResults r1 = t1.run(*world.env, first);
  for (size_t i = 0; i < per_speed; ++i) {
    EXPECT_EQ(t1.grid()[i], t.grid()[i]);
    EXPECT_EQ(r1.ideal[i], r.ideal[i]);
    for (size_t p = 0; p < per_cell; ++p)
      EXPECT_EQ(r1.rows[i * per_cell + p], r.rows[i * per_cell + p]);
  }
  // and the other speed is another test: its cells start at 20 m/s and differ somewhere
  bool differs = false;
  for (size_t i = 0; i < per_speed; ++i) {
    EXPECT_EQ(t.grid()[per_speed + i].speed_mps, 20.0);
    for (size_t p = 0; p < per_cell; ++p) {
      differs |= r.rows[(per_speed + i) * per_cell + p].steps != r.rows[i * per_cell + p].steps;
    }
  }
  EXPECT_TRUE(differs);
}

TEST(StandardTest, AReactiveMixIsSkippedWithAFixedEgoAndNoTrafficNetwork) {
  config::Config c = small("three_vehicle");
  c.test.traffic_policies = {TrafficPolicy::kConstant};
  c.test.traffic_mixes = {*config::parse_mix("constant+random"),
                          *config::parse_mix("constant+reactive")};
  StandardTest t(c, EgoSpec::parse("accel"), std::nullopt);
  ASSERT_EQ(t.mixes().size(), 1u);
  EXPECT_EQ(t.mixes()[0].name(), "constant+random");
  ASSERT_EQ(t.skipped().size(), 1u);
  EXPECT_EQ(t.skipped()[0].name(), "constant+reactive");
  EXPECT_THAT(t.skipped()[0].reason, ::testing::HasSubstr("--traffic-checkpoint"));
}

}  // namespace
}  // namespace rampmerge::evaluation
