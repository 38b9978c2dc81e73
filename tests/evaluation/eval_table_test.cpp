#include "evaluation/eval_table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "evaluation/ego_spec.hpp"

namespace rampmerge::evaluation {
namespace {

CellStats row(int64_t cell, TrafficPolicy p, double accel_sum) {
  CellStats r;
  r.cell = cell;
  r.policy = p;
  r.episodes = 3;
  r.collisions = 2;
  r.front_collisions = 1;
  r.stalls = 1;
  r.traffic_collisions = 0;
  r.successes = 0;
  r.steps = 77;
  r.accel_steps = 7;
  r.decel_steps = 9;
  r.accel_sum = accel_sum;
  r.decel_sum = 0.1 + 0.2;  // not a short decimal: the round trip must be exact
  r.post_merge_collisions = 1;
  r.merges = 2;
  r.rss_violations = 2;
  r.rss_violation_time_s = 0.1 + 0.7;
  r.rss_min_margin_m = accel_sum == 0.0 ? std::numeric_limits<double>::infinity()
                                        : -88.0 / 3.0;  // +inf: no neighbour
  r.min_ttc_s = 2.0 / 3.0;
  r.shield_interventions = 5;
  r.ssm = accel_sum != 0.0;
  r.ssm_conflicts = 3;
  r.ssm_min_ttc_s = 1.0 / 7.0;
  r.ssm_max_drac_mps2 = 0.1 + 0.4;
  r.ssm_min_pet_s = std::numeric_limits<double>::infinity();  // SUMO's NA
  return r;
}

TEST(ShardResults, RoundTripIsBitExact) {
  ShardResults s;
  s.rows = {row(0, TrafficPolicy::kConstant, 1.0 / 3.0),
            row(4, TrafficPolicy::kRandom, std::nextafter(2.5, 3.0)),
            row(4, TrafficPolicy::kReactive, 0.0)};
  s.ideal = {{0, true, false, 0}, {4, false, true, 17}};
  const ShardResults back = parse_shard(serialize(s), "test");
  EXPECT_EQ(back, s);
}

// Issue 18 item 5: a mix's rows and bounds go through a shard and into their place in the table.
TEST(EvalTable, MixRowsRoundTripAndAssembleAfterThePolicies) {
  ShardResults s;
  CellStats mixed = row(1, TrafficPolicy::kConstant, 0.5);
  mixed.mix = 0;
  s.rows = {mixed, row(1, TrafficPolicy::kConstant, 0.25), row(0, TrafficPolicy::kConstant, 1.0)};
  CellStats mixed0 = row(0, TrafficPolicy::kConstant, 2.0);
  mixed0.mix = 0;
  s.rows.push_back(mixed0);
  s.ideal = {{1, false, true, 0, {2}}, {0, true, true, 0, {3}}};
  const ShardResults back = parse_shard(serialize(s), "test");
  ASSERT_EQ(back, s);

  EvalTable t;
  t.grid.resize(2);
  t.policies = {TrafficPolicy::kConstant};
  t.mixes = {*config::parse_mix("constant+random")};
  assemble(t, {back});
  ASSERT_EQ(t.rows_per_cell(), 2u);
  EXPECT_EQ(t.at(1, 1), mixed);
  EXPECT_EQ(t.at(0, 1), mixed0);
  EXPECT_EQ(t.row_name(1), "constant+random");
  EXPECT_EQ(t.row_name(t.at(0, 0)), "constant");
  EXPECT_EQ(best_achievable(t.ideal[1], t.at(1, 1)), 2);
  EXPECT_EQ(best_achievable(t.ideal[0], t.at(0, 0)), 3);  // ego_vs_constant: its 3 episodes
  EXPECT_EQ(mix_bound(t.mixes[0]), MixBound::kPerEpisode);
  EXPECT_EQ(mix_bound(*config::parse_mix("random+reactive")), MixBound::kCooperative);

  // a table without the mix refuses its rows; one whose ideal lacks the bounds too
  EvalTable plain = t;
  plain.mixes.clear();
  EXPECT_THROW(assemble(plain, {back}), Error);
}

TEST(ShardResults, RefusesTruncatedOrForeignText) {
  ShardResults s;
  s.rows = {row(0, TrafficPolicy::kConstant, 1.0)};
  std::string text = serialize(s);
  EXPECT_THROW(parse_shard(text.substr(0, text.size() - 4), "shard.txt"), IoError);
  EXPECT_THROW(parse_shard("hello\n", "shard.txt"), IoError);
  try {
    parse_shard(
        "rampmerge-shard 6\nrow 0 sometimes -1 1 0 0 0 0 1 10 0 0 0x0p+0 0x0p+0 0 0 0 0x0p+0 "
        "inf inf 0 0 0 inf 0x0p+0 inf\nend\n",
        "shard.txt");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("shard.txt:2")) << e.what();
  }
  // an older worker's format, a flag that is not 0/1, a negative episode count
  for (const char* bad :
       {"rampmerge-shard 5\nend\n", "rampmerge-shard 6\nideal 0 1 2 0 0\nend\n",
        "rampmerge-shard 6\nideal 0 1 1 -3 0\nend\n", "rampmerge-shard 6\nideal 0 1\nend\n",
        // a row of the format before the safety columns, and before the SSM columns
        "rampmerge-shard 6\nrow 0 constant -1 1 0 0 0 0 1 10 0 0 0x0p+0 0x0p+0\nend\n",
        "rampmerge-shard 6\nrow 0 constant -1 1 0 0 0 0 1 10 0 0 0x0p+0 0x0p+0 0 0 0 0x0p+0 inf "
        "inf 0\nend\n",
        // an SSM flag that is not 0/1
        "rampmerge-shard 6\nrow 0 constant -1 1 0 0 0 0 1 10 0 0 0x0p+0 0x0p+0 0 0 0 0x0p+0 inf "
        "inf 0 2 0 inf 0x0p+0 inf\nend\n",
        // a mix bound that is negative or missing, a mix index below -1 (issue 18)
        "rampmerge-shard 6\nideal 0 1 1 0 1 -2\nend\n",
        "rampmerge-shard 6\nideal 0 1 1 0 2 1\nend\n",
        "rampmerge-shard 6\nrow 0 constant -2 1 0 0 0 0 1 10 0 0 0x0p+0 0x0p+0 0 0 0 0x0p+0 inf "
        "inf 0 0 0 inf 0x0p+0 inf\nend\n"}) {
    EXPECT_THROW(parse_shard(bad, "shard.txt"), IoError) << bad;
  }
}

TEST(EvalTable, AssembleOrdersShardsByCellAndPolicy) {
  EvalTable t;
  t.grid.resize(3);
  t.policies = {TrafficPolicy::kConstant, TrafficPolicy::kRandom};
  ShardResults a, b;
  // worker 0 ran cells 0 and 2, worker 1 cell 1, each in its own order
  a.rows = {row(2, TrafficPolicy::kRandom, 6), row(2, TrafficPolicy::kConstant, 5),
            row(0, TrafficPolicy::kConstant, 1), row(0, TrafficPolicy::kRandom, 2)};
  b.rows = {row(1, TrafficPolicy::kConstant, 3), row(1, TrafficPolicy::kRandom, 4)};
  a.ideal = {{2, false, true}, {0, false, false}};
  b.ideal = {{1, true, true}};
  assemble(t, {b, a});
  ASSERT_EQ(t.rows.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(t.rows[size_t(i)].accel_sum, double(i + 1));
  EXPECT_EQ(t.at(1, 1).policy, TrafficPolicy::kRandom);
  ASSERT_EQ(t.ideal.size(), 3u);
  EXPECT_TRUE(t.ideal[1].cooperative);
  EXPECT_TRUE(t.ideal[2].ego_vs_constant);

  // a missing cell or a cell given twice is an error, not a silent zero
  EXPECT_THROW(assemble(t, {a}), Error);
  EXPECT_THROW(assemble(t, {a, b, b}), Error);
}

TEST(EvalTable, ShardsPartitionTheGrid) {
  std::vector<int> seen(11, 0);
  for (int i = 0; i < 3; ++i) {
    for (size_t c : shard_cells(11, i, 3)) ++seen[c];
  }
  for (int s : seen) EXPECT_EQ(s, 1);
  EXPECT_EQ(shard_cells(11, 1, 3), (std::vector<size_t>{1, 4, 7, 10}));
}

TEST(CellStats, MeansOfAccelAndDecel) {
  CellStats r;
  EXPECT_EQ(r.mean_accel(), 0.0);  // no steps: 0, not NaN
  EXPECT_EQ(r.mean_decel(), 0.0);
  r.accel_steps = 4;
  r.accel_sum = 6.0;
  r.decel_steps = 2;
  r.decel_sum = 7.0;
  EXPECT_EQ(r.mean_accel(), 1.5);
  EXPECT_EQ(r.mean_decel(), 3.5);  // a positive magnitude
}

TEST(EgoSpec, ParsesEveryFormAndRefusesOthers) {
  EXPECT_EQ(EgoSpec::parse("constant").kind, EgoSpec::Kind::kFixed);
  EXPECT_EQ(EgoSpec::parse("brake").name, "brake");
  EXPECT_EQ(EgoSpec::parse("ideal").kind, EgoSpec::Kind::kIdeal);
  EXPECT_EQ(EgoSpec::parse("cell_plan").kind, EgoSpec::Kind::kCellPlan);
  EXPECT_EQ(EgoSpec::parse("cell_plan").text(), "cell_plan");
  EXPECT_EQ(EgoSpec::parse("replan").kind, EgoSpec::Kind::kReplan);
  const EgoSpec c = EgoSpec::parse("checkpoint:runs/a b/ckpt.bin");
  EXPECT_EQ(c.kind, EgoSpec::Kind::kCheckpoint);
  EXPECT_EQ(c.checkpoint, std::filesystem::path("runs/a b/ckpt.bin"));
  EXPECT_EQ(c.text(), "checkpoint:runs/a b/ckpt.bin");
  for (const char* bad : {"", "Constant", "ideal2", "checkpoint:", "checkpoint", "reactive"}) {
    try {
      EgoSpec::parse(bad);
      FAIL() << bad;
    } catch (const ConfigError& e) {
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("checkpoint:PATH")) << e.what();
    }
  }
}

}  // namespace
}  // namespace rampmerge::evaluation
