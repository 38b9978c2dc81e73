// Report files from constructed tables: the excess over the ideal tables, number formats, marks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "report/format.hpp"
#include "report/ideal_report.hpp"
#include "report/test_report.hpp"

namespace rampmerge::report {
namespace {

using config::TrafficPolicy;
using evaluation::CellStats;
using evaluation::EvalTable;

// Two cells (gap 5 and 25, L 10, d 0) under constant (1 episode) and random (4 episodes).
config::Config grid_config() {
  config::Config c;
  c.test.gaps_m = {5, 25};
  c.test.ramp_lengths_m = {10};
  c.test.differentials_m = {0};
  return c;
}

EvalTable table(int64_t c0_const, int64_t c0_rand, int64_t c1_const, int64_t c1_rand) {
  EvalTable t;
  t.ego = "constant";
  t.grid = {{5, 10, 0}, {25, 10, 0}};
  t.policies = {TrafficPolicy::kConstant, TrafficPolicy::kRandom};
  auto row = [](int64_t cell, TrafficPolicy p, int64_t eps, int64_t col) {
    CellStats r;
    r.cell = cell;
    r.policy = p;
    r.episodes = eps;
    r.collisions = col;
    r.successes = eps - col;
    r.accel_steps = 2;
    r.accel_sum = 3.0;
    r.decel_steps = 1;
    r.decel_sum = 0.1;
    return r;
  };
  t.rows = {
      row(0, TrafficPolicy::kConstant, 1, c0_const), row(0, TrafficPolicy::kRandom, 4, c0_rand),
      row(1, TrafficPolicy::kConstant, 1, c1_const), row(1, TrafficPolicy::kRandom, 4, c1_rand)};
  return t;
}

TEST(Summary, ExcessOverEachIdealTable) {
  const auto c = grid_config();
  // cell 0 is unavoidable in both tables, cell 1 only against constant traffic
  EvalTable t = table(1, 3, 1, 1);
  t.ideal = {{0, true, true}, {1, false, true}};
  const auto j = nlohmann::json::parse(summary_json(c, t));
  EXPECT_EQ(j["collisions"], 6);
  EXPECT_EQ(j["totals"]["episodes"], 10);
  EXPECT_EQ(j["totals"]["occurrence_difference"], 4);  // 8 accel steps - 4 decel steps
  EXPECT_DOUBLE_EQ(j["totals"]["mean_accel"].get<double>(), 1.5);
  // cooperative: cell 0 is doomed in every one of its 5 episodes (4 collisions: 1 below the
  // ideal, which means a traffic collision or a search gap); cell 1 owes nothing (2 excess)
  const auto& coop = j["ideal"]["cooperative"];
  EXPECT_EQ(coop["excess"], (4 - 5) + 2);
  EXPECT_EQ(coop["excess_cells"], 1);
  EXPECT_EQ(coop["below_ideal_cells"], 1);
  EXPECT_EQ(coop["unavoidable_cells"], 1);
  EXPECT_EQ(coop["per_gap"]["25"]["excess"], 2);
  // ego_vs_constant compares the constant episode: 1 - 1 in both cells
  const auto& evc = j["ideal"]["ego_vs_constant"];
  EXPECT_EQ(evc["excess"], 0);
  EXPECT_EQ(evc["excess_cells"], 0);
  EXPECT_EQ(evc["unavoidable_cells"], 2);
  // ego_vs_random is not known here (0 unavoidable episodes): every random collision is excess
  const auto& evr = j["ideal"]["ego_vs_random"];
  EXPECT_EQ(evr["excess"], 3 + 1);
  EXPECT_EQ(evr["excess_cells"], 2);
  EXPECT_EQ(evr["unavoidable_episodes"], 0);
  // best achievable: both constant episodes are forced (ego_vs_constant), no random one is known
  EXPECT_EQ(j["ideal"]["best_achievable"]["excess"], 6 - 2);
  EXPECT_EQ(j["ideal"]["best_achievable"]["unavoidable_episodes"], 2);
  // without ideal verdicts there is no excess, and says so
  t.ideal.clear();
  EXPECT_TRUE(nlohmann::json::parse(summary_json(c, t))["ideal"].is_null());
}

TEST(Summary, BestAchievableCountsWhatNoControllerAvoids) {
  const auto c = grid_config();
  // cell 0: constant collision forced, 2 of its 3 random collisions forced; cell 1: the constant
  // episode avoidable, 1 random forced
  EvalTable t = table(1, 3, 0, 1);
  t.ideal = {{0, true, true, 2}, {1, false, false, 1}};
  const auto j = nlohmann::json::parse(summary_json(c, t));
  const auto& evr = j["ideal"]["ego_vs_random"];
  EXPECT_EQ(evr["excess"], (3 - 2) + (1 - 1));
  EXPECT_EQ(evr["excess_cells"], 1);
  EXPECT_EQ(evr["unavoidable_cells"], 2);
  EXPECT_EQ(evr["unavoidable_episodes"], 3);
  const auto& best = j["ideal"]["best_achievable"];
  EXPECT_EQ(best["unavoidable_episodes"], (1 + 2) + (0 + 1));
  EXPECT_EQ(best["excess"], (4 - 3) + (1 - 1));
  EXPECT_EQ(best["excess_cells"], 1);
  EXPECT_EQ(best["per_gap"]["5"]["excess"], 1);
  EXPECT_EQ(best["per_gap"]["25"]["excess"], 0);
  // cooperative: cell 0 doomed in all 5 episodes (4 collisions), cell 1 has 1 collision too many
  EXPECT_EQ(j["ideal"]["cooperative"]["excess"], (4 - 5) + 1);
  // bounds.csv: the same per cell
  EXPECT_EQ(bounds_csv(t),
            "gap,ramp_length,differential,cooperative,ego_vs_constant,ego_vs_random,"
            "episodes,best_achievable,collisions,excess\n"
            "5,10,0,1,1,2,5,3,4,1\n"
            "25,10,0,0,0,1,5,1,1,0\n");
  // tables.md has the same numbers per gap: cells with excess (collisions above)
  const std::string md = tables_markdown(c, t);
  EXPECT_THAT(md, ::testing::HasSubstr("## Excess over the ideal tables")) << md;
  EXPECT_THAT(md, ::testing::HasSubstr("| 5 | 0 (-1) | 0 (0) | 1 (1) | 1 (1) | 3 |")) << md;
  EXPECT_THAT(md, ::testing::HasSubstr("| 25 | 1 (1) | 0 (0) | 0 (0) | 0 (0) | 1 |")) << md;
}

TEST(Summary, IsDeterministicAndCsvUsesShortestNumbers) {
  const auto c = grid_config();
  EvalTable t = table(0, 1, 0, 0);
  t.ideal = {{0, false, false}, {1, false, false}};
  EXPECT_EQ(summary_json(c, t), summary_json(c, t));
  const std::string csv = collisions_csv(t);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "gap,ramp_length,differential,policy,episodes,collisions,front_collisions,stalls,"
            "traffic_collisions,mean_accel,mean_decel,accel_steps,decel_steps");
  EXPECT_THAT(csv, ::testing::HasSubstr("\n5,10,0,random,4,1,0,0,0,1.5,0.1,2,1\n")) << csv;
}

TEST(Tables, MixedAndPerPolicyWithIdealMarks) {
  const auto c = grid_config();
  EvalTable t = table(1, 3, 0, 1);
  t.ideal = {{0, true, true}, {1, false, true}};
  const std::string md = tables_markdown(c, t);
  // mixed: cell 0 has 4 of 5 (80 %), bold as cooperatively unavoidable; cell 1 1 of 5, italic
  EXPECT_THAT(md, ::testing::HasSubstr("| 10 | **80.0** |")) << md;
  EXPECT_THAT(md, ::testing::HasSubstr("| 10 | *20.0* |")) << md;
  // per policy: constant traffic, cell 0 is 1 of 1
  EXPECT_THAT(md, ::testing::HasSubstr("## Traffic policy constant"));
  EXPECT_THAT(md, ::testing::HasSubstr("| 10 | **100.0** |")) << md;
}

TEST(Standing, TheEgoNextToTheBestAchievableAndTheBaselines) {
  const auto c = grid_config();
  EvalTable t = table(1, 3, 0, 1);
  t.ideal = {{0, true, true, 2}, {1, false, false, 1}};
  t.rows[1].stalls = 1;
  t.rows[1].collisions = 2;
  const Standing mine = standing_of(t);
  EXPECT_EQ(mine.ego, "constant");
  EXPECT_EQ(mine.episodes, 10);
  EXPECT_EQ(mine.collisions, 1 + 2 + 0 + 1);
  EXPECT_EQ(mine.stalls, 1);
  EXPECT_EQ(mine.bound, (1 + 2) + (0 + 1));
  const Standing brake{"brake", 10, 6, 5, 0, 4};
  const std::string md = standing_markdown(mine, {brake});
  EXPECT_THAT(md, ::testing::HasSubstr("| **constant** | 4 | 1 (10.0 %) | 0 |")) << md;
  EXPECT_THAT(md, ::testing::HasSubstr("| best achievable | 4 | 0 | 0 |")) << md;
  EXPECT_THAT(md, ::testing::HasSubstr("| `brake` | 6 | 5 (50.0 %) | 2 |")) << md;
  // tables.md opens with it; summary.json carries the baselines and the bound
  const std::string tables = tables_markdown(c, t, {brake});
  EXPECT_LT(tables.find("## Where it stands"), tables.find("## Summary")) << tables;
  const auto j = nlohmann::json::parse(summary_json(c, t, {brake}));
  EXPECT_EQ(j["standing"]["best_achievable"], 4);
  EXPECT_EQ(j["standing"]["baselines"][0]["ego"], "brake");
  EXPECT_EQ(j["standing"]["baselines"][0]["stalls"], 5);
  // without baselines neither has the section
  EXPECT_THAT(tables_markdown(c, t), ::testing::Not(::testing::HasSubstr("## Where it stands")));
  EXPECT_FALSE(nlohmann::json::parse(summary_json(c, t)).contains("standing"));
}

// A fourth policy row, `sumo` (issue 18 item 6): no ideal table bounds SUMO's drivers, so the
// outputs say n/a there and every comparison with a bound leaves those rows out, rather than
// inventing a number.
TEST(Summary, SumoTrafficRowsHaveNoBestAchievable) {
  auto c = grid_config();
  c.test.traffic_policies = {TrafficPolicy::kConstant, TrafficPolicy::kRandom,
                             TrafficPolicy::kSumo};
  EvalTable t = table(1, 3, 0, 1);
  t.policies.push_back(TrafficPolicy::kSumo);
  auto sumo_row = [](int64_t cell, int64_t col) {
    CellStats r;
    r.cell = cell;
    r.policy = TrafficPolicy::kSumo;
    r.episodes = 1;
    r.collisions = col;
    return r;
  };
  t.rows.insert(t.rows.begin() + 2, sumo_row(0, 1));
  t.rows.push_back(sumo_row(1, 1));
  t.ideal = {{0, true, true, 2}, {1, false, false, 1}};
  // the bound is the three-policy one of BestAchievableCountsWhatNoControllerAvoids
  EXPECT_EQ(evaluation::best_achievable(t.ideal[0], TrafficPolicy::kSumo, 1), std::nullopt);
  EXPECT_EQ(bounds_csv(t),
            "gap,ramp_length,differential,cooperative,ego_vs_constant,ego_vs_random,"
            "episodes,best_achievable,collisions,excess\n"
            "5,10,0,1,1,2,5,3,4,1\n"
            "25,10,0,0,0,1,5,1,1,0\n");
  const auto j = nlohmann::json::parse(summary_json(c, t));
  EXPECT_EQ(j["collisions"], 4 + 1 + 2);  // the raw counts keep every row
  EXPECT_EQ(j["per_policy"]["sumo"]["collisions"], 2);
  EXPECT_EQ(j["ideal"]["best_achievable"]["excess"], 1);
  EXPECT_EQ(j["ideal"]["cooperative"]["excess"], (4 - 5) + 1);
  EXPECT_EQ(j["ideal"]["not_covered"]["policies"], nlohmann::json::array({"sumo"}));
  const Standing mine = standing_of(t);
  EXPECT_EQ(mine.collisions, 7);
  EXPECT_EQ(mine.unbounded_collisions, 2);
  EXPECT_THAT(standing_markdown(mine, {}),
              ::testing::HasSubstr("| **constant** | 7 | 0 (0.0 %) | 1 |"));
  const std::string md = tables_markdown(c, t);
  EXPECT_THAT(md, ::testing::HasSubstr("Best achievable: n/a for `sumo` traffic")) << md;
  EXPECT_THAT(md, ::testing::HasSubstr("## Traffic policy sumo")) << md;
  EXPECT_THAT(md, ::testing::HasSubstr("| sumo | 2 | 2 |")) << md;
  // without a `sumo` row none of it appears
  EvalTable plain = table(1, 3, 0, 1);
  plain.ideal = t.ideal;
  EXPECT_FALSE(nlohmann::json::parse(summary_json(c, plain))["ideal"].contains("not_covered"));
  EXPECT_THAT(tables_markdown(c, plain), ::testing::Not(::testing::HasSubstr("n/a")));
}

TEST(IdealCsv, ReadsBackAndRefusesMalformedFiles) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("rampmerge_report_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto good = dir / "ideal.csv";
  std::ofstream(good) << "table,gap,ramp_length,differential,unavoidable\ncooperative,5,10,0,1\n"
                         "ego_vs_constant,5,10,0,1\nego_vs_constant,5,10,5,0\n";
  const IdealFlags f = read_ideal_csv(good);
  EXPECT_TRUE(f.cooperative.at({5, 10, 0}));
  EXPECT_FALSE(f.ego_vs_constant.at({5, 10, 5}));
  for (const char* bad :
       {"gap,ramp\n", "table,gap,ramp_length,differential,unavoidable\nideal,5,10,0,1\n",
        "table,gap,ramp_length,differential,unavoidable\ncooperative,5,x,0,1\n",
        "table,gap,ramp_length,differential,unavoidable\ncooperative,5,10,0,2\n"}) {
    std::ofstream(dir / "bad.csv") << bad;
    try {
      read_ideal_csv(dir / "bad.csv");
      FAIL() << bad;
    } catch (const IoError& e) {
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("bad.csv")) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rampmerge::report
