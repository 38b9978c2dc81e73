// The standard test's runner on small grids in real SUMO, and its refusals before SUMO starts.
#include "evaluation/standard_test.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>

#include "agent/ddpg_agent.hpp"
#include "agent/state_record.hpp"
#include "core/error.hpp"
#include "evaluation/network_policy.hpp"
#include "observation/observation.hpp"
#include "scratch.hpp"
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

// A checkpoint of the trainer's layout: untrained merge and traffic networks of the sizes
// `trained` gives them, and its state record.
std::filesystem::path checkpoint_of(const config::Config& trained, const std::string& name) {
  const auto path = testing::scratch_path("rampmerge_prev_action", name);
  agent::DdpgConfig dcfg;
  agent::CheckpointFile file;
  for (const bool merge : {true, false}) {
    const agent::DdpgAgent net(
        merge ? observation::merge_size(trained) : observation::traffic_size(trained), dcfg, 7);
    agent::BinaryWriter w;
    net.save(w);
    file.add_section(merge ? "merge_agent" : "traffic_agent", std::move(w));
  }
  agent::write_state_record(file, trained.observation.include_previous_action);
  file.write(path);
  return path;
}

// A checkpoint trained with the previous action in its state loads only into a config that
// includes it for that network, and a Table-1 one only into a config without it: sizes alone
// cannot tell (a three-vehicle merge state with the previous action has the full scene's 7).
TEST(StandardTest, ACheckpointLoadsOnlyWithThePreviousActionItWasTrainedWith) {
  using config::PreviousAction;
  config::Config plain = small("three_vehicle");
  config::Config both = plain;
  both.observation.include_previous_action = PreviousAction::kBoth;
  config::Config merge_only = plain;
  merge_only.observation.include_previous_action = PreviousAction::kMerge;
  const auto with = checkpoint_of(both, "both.ckpt");
  const auto without = checkpoint_of(plain, "plain.ckpt");
  auto error = [](const std::filesystem::path& p, Network n, const config::Config& c) {
    try {
      (void)load_network_policy(p, n, c);
    } catch (const CheckpointError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // as trained: loads, and acts on a state of its size
  for (const Network n : {Network::kMerge, Network::kTraffic}) {
    EXPECT_EQ(error(with, n, both), "");
    EXPECT_EQ(error(without, n, plain), "");
  }
  // trained with it, a config without it
  std::string e = error(with, Network::kMerge, plain);
  EXPECT_THAT(e, ::testing::HasSubstr("checkpoint '" + with.string() + "'")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("merge network was trained with the previous action")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("include_previous_action = \"both\"")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("the config's \"none\" leaves it out")) << e;
  e = error(with, Network::kTraffic, merge_only);
  EXPECT_THAT(e, ::testing::HasSubstr("traffic network was trained with")) << e;
  EXPECT_EQ(error(with, Network::kMerge, merge_only), "");
  // trained without it, a config with it
  e = error(without, Network::kMerge, both);
  EXPECT_THAT(e, ::testing::HasSubstr("checkpoint '" + without.string() + "'")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("merge network was trained without the previous action"))
      << e;
  EXPECT_THAT(e, ::testing::HasSubstr("the config's \"both\" adds it")) << e;
  EXPECT_EQ(error(without, Network::kTraffic, merge_only), "");
  // a full-scene merge network has 7 inputs too, but no previous action: refused
  config::Config fs = testing::shipped_config("full_scene");
  const auto full = checkpoint_of(fs, "full.ckpt");
  EXPECT_THAT(error(full, Network::kMerge, merge_only), ::testing::HasSubstr("trained without"));
  // and the standard test refuses it before any episode
  EXPECT_THROW(StandardTest(plain, EgoSpec::parse("checkpoint:" + with.string()), std::nullopt),
               CheckpointError);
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

// The causal references: against constant traffic they play the ideal ego's plans; against
// random traffic cell_plan plays one plan per cell chosen on other draws and replan decides as it
// goes, so neither scores below the clairvoyant bound; on a grid with hard random cells cell_plan
// scores above replan.
TEST(StandardTest, TheCausalReferencesNeverBeatTheBound) {
  config::Config c = small("three_vehicle");
  c.test.gaps_m = {5, 15};
  c.test.ramp_lengths_m = {10, 20};
  c.test.differentials_m = {0, 5};
  c.test.random_episodes = 6;
  testing::SumoWorld world(c);
  StandardTest ideal(world.config, EgoSpec::parse("ideal"), std::nullopt);
  std::vector<size_t> cells(ideal.grid().size());
  for (size_t i = 0; i < cells.size(); ++i) cells[i] = i;
  const ShardResults a = ideal.run(*world.env, cells);
  std::map<std::string, int64_t> above;
  for (const char* ego : {"cell_plan", "replan"}) {
    StandardTest causal(world.config, EgoSpec::parse(ego), std::nullopt);
    const ShardResults b = causal.run(*world.env, cells);
    ASSERT_EQ(a.rows.size(), b.rows.size());
    EXPECT_EQ(a.ideal, b.ideal);  // the same bounds
    for (size_t i = 0; i < a.rows.size(); ++i) {
      if (a.rows[i].policy == TrafficPolicy::kConstant) {
        EXPECT_EQ(b.rows[i], a.rows[i]) << ego << " cell " << a.rows[i].cell;
      } else {
        EXPECT_GE(b.rows[i].collisions, a.rows[i].collisions) << ego << " cell " << a.rows[i].cell;
        above[ego] += b.rows[i].collisions - a.rows[i].collisions;
      }
    }
  }
  EXPECT_GT(above["cell_plan"], above["replan"]);  // deciding as it goes beats one plan per cell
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
