// `rampmerge test` and `rampmerge ideal` as a user runs them (the real binary, RAMPMERGE_BIN),
// on a reduced grid: --jobs 2 equals --jobs 1 byte for byte, every output file has its schema,
// and bad input fails with a clear message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "run_command.hpp"
#include "scratch.hpp"

namespace rampmerge {
namespace {

namespace fs = std::filesystem;
using testing::run_rampmerge;
using testing::slurp;

fs::path temp_dir(const std::string& name) {
  const fs::path p = testing::scratch_path("rampmerge_test_cmd", name);
  fs::create_directories(p);
  return p;
}

// A small three-vehicle grid: 2 gaps x 3 ramp lengths x 3 differentials.
fs::path small_config(const fs::path& dir, const std::string& extra = "") {
  const fs::path p = dir / "small.toml";
  std::ofstream(p)
      << "seed = 7\n[scene]\nkind = \"three_vehicle\"\nnetwork = \"" RAMPMERGE_SOURCE_DIR
         "/sumo_networks/taper\"\n[test]\ngaps_m = [5.0, 25.0]\nramp_lengths_m = [10.0, 30.0, "
         "100.0]\n"
         "differentials_m = [-10.0, 0.0, 10.0]\nrandom_episodes = 3\n"
      << extra;
  return p;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(p));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::string c;
    std::istringstream ls(line);
    while (std::getline(ls, c, ',')) cols.push_back(c);
    rows.push_back(cols);
  }
  return rows;
}

// --set overrides keys of the config file, in the workers too: one gap and random traffic only
// give 9 cells of 3 episodes, the same bytes with --jobs 2 as with the key in the file; a wrong key
// is refused naming it.
TEST(TestCommand, SetOverridesConfigKeysInEveryWorker) {
  const fs::path dir = temp_dir("set");
  const fs::path cfg = small_config(dir);
  const fs::path in_file = temp_dir("set_in_file") / "small.toml";
  {
    std::string text = slurp(small_config(in_file.parent_path()));
    text.replace(text.find("gaps_m = [5.0, 25.0]"), 20, "gaps_m = [5.0]");
    std::ofstream(in_file) << text << "traffic_policies = [\"random\"]\n";
  }
  const fs::path one = dir / "one", two = dir / "two";
  const std::string sets = " --set 'test.gaps_m=[5.0]' --set 'test.traffic_policies=[\"random\"]'";
  const auto r1 =
      run_rampmerge("test --config " + in_file.string() + " --ego replan --out " + one.string());
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  const auto r2 = run_rampmerge("test --config " + cfg.string() + " --ego replan --jobs 2" + sets +
                                " --out " + two.string());
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  for (const char* f : {"collisions.csv", "bounds.csv"}) {
    EXPECT_EQ(slurp(one / f), slurp(two / f)) << f;
  }
  EXPECT_EQ(read_csv(two / "collisions.csv").size(), 10u);  // the header and 9 cells
  const auto bad =
      run_rampmerge("test --config " + cfg.string() +
                    " --ego brake --set 'test.gapz_m=[5.0]' --out " + (dir / "bad").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, ::testing::HasSubstr("test.gapz_m")) << bad.err;
}

// A fourth policy row, `sumo` (issue 18 item 6), on taper_2lane (SUMO's drivers can change lanes
// there): every cell gets its row, --jobs 2 gives the same bytes (each `sumo` episode starts from
// one saved SUMO state, whatever its worker ran before), and the outputs say the best achievable is
// n/a for it.
TEST(TestCommand, SumoTrafficIsAFourthPolicyRowWithoutABound) {
  const fs::path dir = temp_dir("sumo");
  fs::path cfg = small_config(dir, "traffic_policies = [\"constant\", \"random\", \"sumo\"]\n");
  {
    std::string text = slurp(cfg);
    text.replace(text.find("sumo_networks/taper\""), 20, "sumo_networks/taper_2lane\"");
    std::ofstream(cfg) << text;
  }
  const fs::path one = dir / "one", two = dir / "two";
  const auto r1 =
      run_rampmerge("test --config " + cfg.string() + " --ego constant --out " + one.string());
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  const auto r2 = run_rampmerge("test --config " + cfg.string() +
                                " --ego constant --jobs 2 --out " + two.string());
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  for (const char* f : {"collisions.csv", "bounds.csv", "safety.csv", "tables.md"}) {
    EXPECT_EQ(slurp(one / f), slurp(two / f)) << f;
  }
  const auto rows = read_csv(one / "collisions.csv");
  int sumo = 0;
  for (const auto& r : rows) sumo += r.size() > 4 && r[3] == "sumo" && r[4] == "1";
  EXPECT_EQ(sumo, 18);  // one episode in each of the 18 cells
  const auto j = nlohmann::json::parse(slurp(one / "summary.json"));
  EXPECT_EQ(j["policies"], nlohmann::json::array({"constant", "random", "sumo"}));
  EXPECT_EQ(j["per_policy"]["sumo"]["episodes"], 18);
  EXPECT_EQ(j["ideal"]["not_covered"]["policies"], nlohmann::json::array({"sumo"}));
  EXPECT_THAT(slurp(one / "tables.md"), ::testing::HasSubstr("n/a for `sumo` traffic"));
  // bounds.csv counts the constant and random episodes only: 1 + 3 per cell
  const auto bounds = read_csv(one / "bounds.csv");
  ASSERT_EQ(bounds.size(), 19u);
  for (size_t i = 1; i < bounds.size(); ++i) EXPECT_EQ(bounds[i][6], "4") << i;
}

TEST(TestCommand, JobsTwoEqualsJobsOneByteForByte) {
  const fs::path dir = temp_dir("jobs");
  const fs::path cfg = small_config(dir);
  for (const char* ego : {"random", "ideal"}) {
    const fs::path one = dir / (std::string(ego) + "_1"), two = dir / (std::string(ego) + "_2");
    const auto r1 =
        run_rampmerge("test --config " + cfg.string() + " --ego " + ego + " --out " + one.string());
    ASSERT_EQ(r1.exit_code, 0) << r1.err;
    const auto r2 = run_rampmerge("test --config " + cfg.string() + " --ego " + ego + " --out " +
                                  two.string() + " --jobs 2");
    ASSERT_EQ(r2.exit_code, 0) << r2.err;
    for (const char* f : {"collisions.csv", "summary.json", "tables.md", "bounds.csv"}) {
      const std::string a = slurp(one / f);
      EXPECT_FALSE(a.empty()) << f;
      EXPECT_EQ(a, slurp(two / f)) << ego << ": " << f << " differs between --jobs 1 and --jobs 2";
    }
    // no worker files are left behind
    for (const auto& e : fs::directory_iterator(two)) {
      EXPECT_THAT(e.path().filename().string(), ::testing::Not(::testing::HasSubstr(".shard")))
          << e.path();
    }
  }
}

TEST(TestCommand, OutputFilesHaveTheirSchemas) {
  const fs::path dir = temp_dir("schema");
  const fs::path cfg = small_config(dir);
  const fs::path out = dir / "out";
  const auto r =
      run_rampmerge("test --config " + cfg.string() + " --ego constant --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("reactive traffic skipped")) << r.err;

  // collisions.csv: the exact header, one row per cell and run policy, grid order
  const auto rows = read_csv(out / "collisions.csv");
  ASSERT_EQ(rows.size(), 1u + 18u * 2u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"gap", "ramp_length", "differential", "policy",
                                               "episodes", "collisions", "front_collisions",
                                               "stalls", "traffic_collisions", "mean_accel",
                                               "mean_decel", "accel_steps", "decel_steps"}));
  EXPECT_EQ(rows[1], (std::vector<std::string>{"5", "10", "-10", "constant", "1", rows[1][5], "0",
                                               "0", rows[1][8], "0", "0", "0", "0"}));
  int64_t collisions = 0, episodes = 0, traffic_collisions = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 13u) << i;
    EXPECT_EQ(rows[i][6], "0") << i;  // no front merge vehicle in three_vehicle
    traffic_collisions += std::stoi(rows[i][8]);
    EXPECT_EQ(rows[i][3], i % 2 ? "constant" : "random");
    EXPECT_EQ(rows[i][4], i % 2 ? "1" : "3");
    const int c = std::stoi(rows[i][5]);
    EXPECT_GE(c, 0);
    EXPECT_LE(c, std::stoi(rows[i][4]));
    collisions += c;
    episodes += std::stoi(rows[i][4]);
  }

  // summary.json: totals that add up, per policy, skipped reactive, both ideal tables' excess
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["ego"], "constant");
  EXPECT_EQ(j["grid"]["cells"], 18);
  EXPECT_EQ(j["collisions"], collisions);
  EXPECT_EQ(j["totals"]["episodes"], episodes);
  EXPECT_EQ(j["per_policy"]["constant"]["episodes"], 18);
  EXPECT_EQ(j["per_policy"]["random"]["episodes"], 54);
  EXPECT_EQ(j["per_policy"]["constant"]["collisions"].get<int64_t>() +
                j["per_policy"]["random"]["collisions"].get<int64_t>(),
            collisions);
  EXPECT_EQ(j["skipped_policies"][0]["policy"], "reactive");
  EXPECT_EQ(j["traffic_collisions"], traffic_collisions);
  EXPECT_EQ(j["front_collisions"], 0);
  EXPECT_DOUBLE_EQ(j["uncensored_collision_rate"].get<double>(),
                   double(collisions) / double(episodes - traffic_collisions));
  EXPECT_TRUE(j["stalls"].is_number_integer());
  EXPECT_TRUE(j["traffic_collisions"].is_number_integer());
  for (const char* t : {"cooperative", "ego_vs_constant", "ego_vs_random", "best_achievable"}) {
    ASSERT_TRUE(j["ideal"][t].is_object()) << t;
    for (const char* k :
         {"excess", "excess_cells", "below_ideal_cells", "unavoidable_cells", "per_gap"}) {
      EXPECT_TRUE(j["ideal"][t].contains(k)) << t << " " << k;
    }
    EXPECT_TRUE(j["ideal"][t]["per_gap"].contains("5")) << t;
    EXPECT_TRUE(j["ideal"][t]["per_gap"].contains("25")) << t;
  }
  // the constant ego under constant traffic: the ideal cells it collides in are no excess
  EXPECT_GE(j["ideal"]["ego_vs_constant"]["excess"].get<int64_t>(), 0);
  // no controller beats the best achievable
  EXPECT_EQ(j["ideal"]["best_achievable"]["below_ideal_cells"], 0);
  EXPECT_EQ(j["ideal"]["ego_vs_random"]["below_ideal_cells"], 0);

  // bounds.csv: one row per cell; the bound never exceeds the cell's episodes, and the excess
  // column adds up to summary.json's
  const auto bounds = read_csv(out / "bounds.csv");
  ASSERT_EQ(bounds.size(), 1u + 18u);
  EXPECT_EQ(bounds[0],
            (std::vector<std::string>{"gap", "ramp_length", "differential", "cooperative",
                                      "ego_vs_constant", "ego_vs_random", "episodes",
                                      "best_achievable", "collisions", "excess"}));
  int64_t excess = 0, bound_collisions = 0;
  for (size_t i = 1; i < bounds.size(); ++i) {
    ASSERT_EQ(bounds[i].size(), 10u) << i;
    EXPECT_EQ(bounds[i][6], "4") << i;  // 1 constant + 3 random episodes
    EXPECT_LE(std::stoi(bounds[i][7]), 4) << i;
    EXPECT_LE(std::stoi(bounds[i][5]), 3) << i;
    EXPECT_EQ(std::stoi(bounds[i][9]), std::stoi(bounds[i][8]) - std::stoi(bounds[i][7])) << i;
    excess += std::stoi(bounds[i][9]);
    bound_collisions += std::stoi(bounds[i][8]);
  }
  EXPECT_EQ(excess, j["ideal"]["best_achievable"]["excess"].get<int64_t>());
  EXPECT_EQ(bound_collisions, collisions);

  // tables.md: a mixed table and one per policy, for every gap
  const std::string md = slurp(out / "tables.md");
  for (const char* s :
       {"## All policies mixed", "## Traffic policy constant", "## Traffic policy random",
        "### gap 5 m", "### gap 25 m", "| L \\ d | -10 | 0 | 10 |", "Not run: reactive"}) {
    EXPECT_THAT(md, ::testing::HasSubstr(s)) << s;
  }
  // run.json holds what differs between runs
  const auto run = nlohmann::json::parse(slurp(out / "run.json"));
  EXPECT_EQ(run["jobs"], 1);
  EXPECT_TRUE(run["wall_s"].is_number());
}

// --baselines: the same test for fixed egos, each a report of its own, and the standing table in
// the ego's tables.md, summary.json and on stdout.
TEST(TestCommand, BaselinesStandBesideTheEgo) {
  const fs::path dir = temp_dir("baselines");
  const fs::path cfg = small_config(dir);
  const fs::path out = dir / "out";
  const auto r =
      run_rampmerge("test --config " + cfg.string() +
                    " --ego accel --baselines brake,constant --out " + out.string() + " --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto brake = nlohmann::json::parse(slurp(out / "baselines" / "brake" / "summary.json"));
  const auto constant =
      nlohmann::json::parse(slurp(out / "baselines" / "constant" / "summary.json"));
  EXPECT_EQ(brake["ego"], "brake");
  EXPECT_EQ(constant["ego"], "constant");
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["standing"]["baselines"][0]["collisions"], brake["collisions"]);
  EXPECT_EQ(j["standing"]["baselines"][1]["stalls"], constant["stalls"]);
  // the bound is the same episodes' whoever drives
  const int64_t bound = j["standing"]["best_achievable"];
  EXPECT_EQ(bound, j["collisions"].get<int64_t>() -
                       j["ideal"]["best_achievable"]["excess"].get<int64_t>());
  EXPECT_EQ(bound, brake["collisions"].get<int64_t>() -
                       brake["ideal"]["best_achievable"]["excess"].get<int64_t>());
  const std::string md = slurp(out / "tables.md");
  EXPECT_THAT(md, ::testing::HasSubstr("## Where it stands"));
  EXPECT_THAT(md, ::testing::HasSubstr("| `brake` | " +
                                       std::to_string(brake["collisions"].get<int64_t>()) + " |"))
      << md;
  EXPECT_THAT(r.out, ::testing::HasSubstr("| best achievable | " + std::to_string(bound) + " |"))
      << r.out;
  // a checkpoint is not a baseline
  const auto bad =
      run_rampmerge("test --config " + cfg.string() +
                    " --ego accel --baselines checkpoint:x.ckpt --out " + (dir / "bad").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, ::testing::HasSubstr("--baselines 'checkpoint:x.ckpt'")) << bad.err;
}

// The safety outputs (docs/model.md §8, Safety): the post-merge horizon leaves collisions.csv as
// it was byte for byte and only adds to safety.csv; the RSS shield intervenes, says so, and its
// results do not depend on --jobs either.
TEST(TestCommand, PostMergeHorizonAndShieldReportSafetyApart) {
  const fs::path dir = temp_dir("safety");
  const fs::path plain = small_config(dir);
  const fs::path horizon_cfg = dir / "horizon.toml";
  fs::copy_file(plain, horizon_cfg, fs::copy_options::overwrite_existing);
  std::ofstream(horizon_cfg, std::ios::app) << "post_merge_s = 3.0\n";  // still in [test]
  const fs::path at_merge = dir / "at_merge", horizon = dir / "horizon";
  for (const auto& [cfg, out] : {std::pair{plain, at_merge}, std::pair{horizon_cfg, horizon}}) {
    const auto r =
        run_rampmerge("test --config " + cfg.string() + " --ego random --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(slurp(at_merge / "collisions.csv"), slurp(horizon / "collisions.csv"));

  const auto rows = read_csv(horizon / "safety.csv");
  ASSERT_EQ(rows.size(), 1u + 18u * 2u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{
                         "gap", "ramp_length", "differential", "policy", "episodes", "merges",
                         "rss_violations_at_merge", "mean_rss_violation_time_s", "rss_min_margin_m",
                         "min_ttc_s", "post_merge_collisions", "shield_interventions",
                         "ssm_conflicts", "ssm_min_ttc_s", "ssm_max_drac_mps2", "ssm_min_pet_s"}));
  int64_t merges = 0, violations = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_GE(rows[i].size(), 11u) << i;  // an empty last column is cut by the reader
    merges += std::stoi(rows[i][5]);
    violations += std::stoi(rows[i][6]);
    EXPECT_LE(std::stoi(rows[i][6]), std::stoi(rows[i][5])) << i;
    EXPECT_LE(std::stoi(rows[i][5]), std::stoi(rows[i][4])) << i;
  }
  EXPECT_GT(merges, 0);
  EXPECT_GT(violations, 0);  // gaps of 5 and 25 m are far inside RSS's ~89 m at 25 m/s
  const auto sum = nlohmann::json::parse(slurp(horizon / "summary.json"));
  EXPECT_EQ(sum["safety"]["post_merge_s"], 3.0);
  EXPECT_EQ(sum["safety"]["merges"], merges);
  EXPECT_EQ(sum["safety"]["rss_violations_at_merge"], violations);
  EXPECT_THAT(slurp(horizon / "tables.md"),
              ::testing::HasSubstr("## Safety at and after the merge"));
  // the same grid's post-merge time: in violation longer than at the merge alone
  const auto at = nlohmann::json::parse(slurp(at_merge / "summary.json"));
  EXPECT_GE(sum["safety"]["mean_rss_violation_time_s"].get<double>(),
            at["safety"]["mean_rss_violation_time_s"].get<double>());

  // the shield: --jobs 2 equals --jobs 1, interventions counted, run.json says so
  const fs::path s1 = dir / "shield1", s2 = dir / "shield2";
  auto r = run_rampmerge("test --config " + plain.string() + " --ego constant --shield rss --out " +
                         s1.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_rampmerge("test --config " + plain.string() +
                    " --ego constant --shield rss --jobs 2 --out " + s2.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"collisions.csv", "summary.json", "safety.csv"}) {
    EXPECT_EQ(slurp(s1 / f), slurp(s2 / f)) << f;
  }
  const auto shielded = nlohmann::json::parse(slurp(s1 / "summary.json"));
  EXPECT_GT(shielded["safety"]["shield_interventions"].get<int64_t>(), 0);
  EXPECT_EQ(nlohmann::json::parse(slurp(s1 / "run.json"))["shield"], "rss");

  r = run_rampmerge("test --config " + plain.string() + " --ego constant --shield maybe --out " +
                    (dir / "bad").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, ::testing::HasSubstr("--shield")) << r.err;
}

// SUMO's SSM device as an independent check (test --ssm): it changes no collision count, its
// results do not depend on --jobs, and on the constructed constant-traffic episodes its TTC is
// ours wherever both measure one. They differ only where one of them does not measure: SSM logs a
// conflict only below its TTC threshold (3 s), and ours starts at the merge, while SSM watches
// the ego from its start (its collisions at the merge point, before any merge, count there).
TEST(TestCommand, SumoSsmDeviceAgreesWithOurTtc) {
  const fs::path dir = temp_dir("ssm");
  const fs::path cfg = dir / "ssm.toml";
  std::ofstream(cfg)
      << "seed = 7\n[scene]\nkind = \"three_vehicle\"\nnetwork = \"" RAMPMERGE_SOURCE_DIR
         "/sumo_networks/taper\"\n[test]\ngaps_m = [5.0, 10.0, 25.0]\n"
         "ramp_lengths_m = [10.0, 50.0, 100.0]\ndifferentials_m = [-15.0, -5.0, "
         "0.0, 5.0, 15.0]\ntraffic_policies = [\"constant\"]\n";
  const fs::path plain = dir / "plain", one = dir / "one", two = dir / "two";
  for (const auto& [out, extra] :
       {std::pair{plain, ""}, std::pair{one, " --ssm"}, std::pair{two, " --ssm --jobs 2"}}) {
    const auto r = run_rampmerge("test --config " + cfg.string() + " --ego constant --out " +
                                 out.string() + extra);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(slurp(plain / "collisions.csv"), slurp(one / "collisions.csv"));
  for (const char* f : {"collisions.csv", "summary.json", "safety.csv"})
    EXPECT_EQ(slurp(one / f), slurp(two / f)) << f;
  for (const auto& e : fs::directory_iterator(one))  // SUMO's raw output is folded and removed
    EXPECT_NE(e.path().extension(), ".xml") << e.path();
  EXPECT_EQ(nlohmann::json::parse(slurp(one / "run.json"))["ssm"], true);

  const auto off = read_csv(plain / "safety.csv");
  for (size_t i = 1; i < off.size(); ++i) {  // without --ssm its columns are empty
    for (size_t k = 12; k < off[i].size(); ++k) EXPECT_EQ(off[i][k], "") << i;
  }
  const auto rows = read_csv(one / "safety.csv");
  ASSERT_EQ(rows.size(), 1u + 45u);
  ASSERT_EQ(rows[0].size(), 16u);
  int agree = 0, above_threshold = 0;
  int64_t conflicts = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    const auto& r = rows[i];
    ASSERT_GE(r.size(), 15u) << i;  // an empty last column (no PET) is cut by the reader
    conflicts += std::stoll(r[12]);
    if (r[5] != "1") continue;  // no merge: our TTC is not measured
    const double ours = r[9].empty() ? 1e300 : std::stod(r[9]);
    if (r[13].empty()) {  // SSM logged no TTC below its threshold
      EXPECT_GE(ours, 3.0) << "row " << i << ": our TTC " << ours << " s, SSM none";
      ++above_threshold;
    } else {
      EXPECT_NEAR(std::stod(r[13]), ours, 0.006) << "row " << i;  // SSM writes 2 decimals
      ++agree;
    }
  }
  EXPECT_GT(agree, 5);  // the check is not vacuous: both measure TTC in several cells
  EXPECT_GT(above_threshold, 0);
  const auto sum = nlohmann::json::parse(slurp(one / "summary.json"));
  EXPECT_EQ(sum["safety"]["sumo_ssm"]["conflicts"], conflicts);
  EXPECT_TRUE(nlohmann::json::parse(slurp(plain / "summary.json"))["safety"]["sumo_ssm"].is_null());
  EXPECT_THAT(slurp(one / "tables.md"), ::testing::HasSubstr("SSM min TTC (s)"));
}

TEST(IdealCommand, WritesBothTablesWithTheirSchema) {
  const fs::path dir = temp_dir("ideal");
  const fs::path cfg = small_config(dir);
  const auto r =
      run_rampmerge("ideal --config " + cfg.string() + " --out " + (dir / "ideal").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_csv(dir / "ideal" / "ideal.csv");
  ASSERT_EQ(rows.size(), 1u + 2u * 18u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"table", "gap", "ramp_length", "differential",
                                               "unavoidable"}));
  int coop = 0, evc = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 5u);
    EXPECT_EQ(rows[i][0], i <= 18 ? "cooperative" : "ego_vs_constant");
    ASSERT_TRUE(rows[i][4] == "0" || rows[i][4] == "1") << rows[i][4];
    (i <= 18 ? coop : evc) += rows[i][4] == "1";
  }
  // three_vehicle gap 5: L = 10 at d = 0 and 10 is unavoidable in both (tests/ideal derives it)
  EXPECT_EQ(rows[2], (std::vector<std::string>{"cooperative", "5", "10", "0", "1"}));
  EXPECT_EQ(rows[1 + 18 + 2], (std::vector<std::string>{"ego_vs_constant", "5", "10", "10", "1"}));
  EXPECT_GE(evc, coop);
  const std::string md = slurp(dir / "ideal" / "ideal.md");
  for (const char* s :
       {"## cooperative", "## ego_vs_constant", "### gap 5 m", "| 10 | . | X | X |"}) {
    EXPECT_THAT(md, ::testing::HasSubstr(s)) << s << "\n" << md;
  }
  EXPECT_FALSE(slurp(dir / "ideal" / "ideal_plans.csv").empty());
}

// Issue 18 items 4 and 5: a speed axis and a mix. Every per-cell file gains a leading speed
// column, the mix is a row of its own labelled by its name, bounds.csv gives the mix's bound in a
// column named after the oracle that covers it, summary.json and tables.md go per speed; --jobs 2
// still equals --jobs 1 byte for byte.
TEST(TestCommand, ASpeedAxisAndAMixHaveTheirSchemas) {
  const fs::path dir = temp_dir("speeds");
  const fs::path cfg =
      small_config(dir, "speeds_mps = [20.0, 30.0]\ntraffic_mixes = [\"constant+random\"]\n");
  const fs::path out = dir / "out", two = dir / "two";
  auto r = run_rampmerge("test --config " + cfg.string() + " --ego ideal --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_rampmerge("test --config " + cfg.string() + " --ego ideal --out " + two.string() +
                    " --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"collisions.csv", "summary.json", "tables.md", "bounds.csv", "safety.csv"})
    EXPECT_EQ(slurp(out / f), slurp(two / f)) << f << " differs between --jobs 1 and --jobs 2";

  // collisions.csv: speed first, per cell constant, random, then the mix; speed-major
  const auto rows = read_csv(out / "collisions.csv");
  ASSERT_EQ(rows.size(), 1u + 2u * 18u * 3u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{
                         "speed", "gap", "ramp_length", "differential", "policy", "episodes",
                         "collisions", "front_collisions", "stalls", "traffic_collisions",
                         "mean_accel", "mean_decel", "accel_steps", "decel_steps"}));
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 14u) << i;
    EXPECT_EQ(rows[i][0], i <= 54 ? "20" : "30") << i;
    const char* policy[] = {"constant", "random", "constant+random"};
    EXPECT_EQ(rows[i][4], policy[(i - 1) % 3]) << i;
    EXPECT_EQ(rows[i][5], (i - 1) % 3 == 0 ? "1" : "3") << i;
  }
  const auto safety = read_csv(out / "safety.csv");
  ASSERT_EQ(safety.size(), rows.size());
  EXPECT_EQ(safety[0][0], "speed");
  EXPECT_EQ(safety[3][4], "constant+random");

  // bounds.csv: the mix's bound column; the ideal ego reaches every bound exactly
  const auto bounds = read_csv(out / "bounds.csv");
  ASSERT_EQ(bounds.size(), 1u + 36u);
  EXPECT_EQ(bounds[0], (std::vector<std::string>{"speed", "gap", "ramp_length", "differential",
                                                 "cooperative", "ego_vs_constant", "ego_vs_random",
                                                 "per_episode:constant+random", "episodes",
                                                 "best_achievable", "collisions", "excess"}));
  for (size_t i = 1; i < bounds.size(); ++i) {
    EXPECT_EQ(bounds[i][8], "7") << i;  // 1 constant + 3 random + 3 mixed episodes
    EXPECT_LE(std::stoi(bounds[i][7]), 3) << i;
    EXPECT_EQ(bounds[i][11], "0") << i;
  }

  // summary.json: the speeds, the mix and its bound, totals per speed that add up
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["grid"]["speeds_mps"], nlohmann::json::parse("[20.0, 30.0]"));
  EXPECT_EQ(j["grid"]["cells"], 36);
  EXPECT_EQ(j["mixes"][0]["mix"], "constant+random");
  EXPECT_EQ(j["mixes"][0]["bound"], "per_episode");
  EXPECT_EQ(j["per_policy"]["constant+random"]["episodes"], 108);
  EXPECT_EQ(j["ideal"]["mixes"]["constant+random"]["excess"], 0);
  EXPECT_EQ(j["ideal"]["best_achievable"]["excess"], 0);
  int64_t collisions = 0;
  for (const char* v : {"20", "30"}) {
    ASSERT_TRUE(j["per_speed"].contains(v)) << v;
    EXPECT_EQ(j["per_speed"][v]["cells"], 18);
    EXPECT_EQ(j["per_speed"][v]["episodes"], 18 * 7);
    EXPECT_EQ(j["per_speed"][v]["excess"], 0);
    EXPECT_EQ(j["per_speed"][v]["per_policy"]["constant+random"]["episodes"], 54);
    collisions += j["per_speed"][v]["collisions"].get<int64_t>();
  }
  EXPECT_EQ(collisions, j["collisions"].get<int64_t>());

  // tables.md: per speed, each with its tables and the mix's
  const std::string md = slurp(out / "tables.md");
  for (const char* s :
       {"speeds 20, 30 m/s", "mixes constant+random", "## Per speed", "## Speed 20 m/s",
        "## Speed 30 m/s", "### Summary", "### Traffic mix constant+random", "#### gap 25 m",
        "the per-episode search knowing the traffic's draws"}) {
    EXPECT_THAT(md, ::testing::HasSubstr(s)) << s;
  }
}

TEST(TestCommand, ABadSpeedOrMixIsRefusedNamingFileAndKey) {
  const fs::path dir = temp_dir("bad_speed");
  for (const char* extra : {"speeds_mps = [20.0, -5.0]\n", "traffic_mixes = [\"constant+fast\"]\n",
                            "traffic_mixes = [\"constant,random\"]\n"}) {
    const fs::path cfg = small_config(dir, extra);
    const auto r = run_rampmerge("test --config " + cfg.string() + " --ego constant --out " +
                                 (dir / "x").string());
    EXPECT_NE(r.exit_code, 0) << extra;
    EXPECT_THAT(r.err, ::testing::HasSubstr(cfg.string())) << r.err;
    EXPECT_THAT(r.err,
                ::testing::HasSubstr(extra[0] == 's' ? "test.speeds_mps" : "test.traffic_mixes"))
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "x" / "collisions.csv"));
  }
}

TEST(TestCommand, BadInputFailsWithAClearMessage) {
  const fs::path dir = temp_dir("bad");
  const fs::path cfg = small_config(dir);
  const std::string base = "test --config " + cfg.string() + " --out " + (dir / "x").string();

  auto r = run_rampmerge(base + " --ego sometimes");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, ::testing::HasSubstr("unknown ego 'sometimes'")) << r.err;

  r = run_rampmerge(base + " --ego checkpoint:" + (dir / "missing.ckpt").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, ::testing::HasSubstr((dir / "missing.ckpt").string() + "': no such file"))
      << r.err;

  r = run_rampmerge(base + " --ego constant --traffic-checkpoint " +
                    (dir / "traffic.ckpt").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, ::testing::HasSubstr("traffic.ckpt")) << r.err;

  // an empty grid is refused, naming the file and the key
  const fs::path empty = dir / "empty.toml";
  std::ofstream(empty) << "[scene]\nnetwork = \"" RAMPMERGE_SOURCE_DIR
                          "/sumo_networks/taper\"\n[test]\ngaps_m = []\n";
  for (const char* cmd : {"test --ego constant", "ideal"}) {
    r = run_rampmerge(std::string(cmd) + " --config " + empty.string() + " --out " +
                      (dir / "y").string());
    EXPECT_NE(r.exit_code, 0) << cmd;
    EXPECT_THAT(r.err, ::testing::HasSubstr(empty.string())) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr("test.gaps_m")) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "x" / "collisions.csv"));

  // a missing config is a usage error of both commands
  r = run_rampmerge("ideal --config " + (dir / "nope.toml").string() + " --out " +
                    (dir / "z").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, ::testing::HasSubstr("nope.toml")) << r.err;
}

}  // namespace
}  // namespace rampmerge
