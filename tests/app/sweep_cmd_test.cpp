// `rampmerge sweep` as a user runs it: 2 variants x 2 seeds on a tiny budget, the table's
// arithmetic from the jobs' own best.csv, resume, and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run_command.hpp"
#include "scratch.hpp"

namespace rampmerge {
namespace {

namespace fs = std::filesystem;
using testing::run_rampmerge;
using testing::slurp;

fs::path tiny_config() {
  const fs::path p = testing::scratch_path("rampmerge_sweep", "tiny.toml");
  std::ofstream(p)
      << "seed = 1\n[scene]\nkind = \"three_vehicle\"\nnetwork = \"" RAMPMERGE_SOURCE_DIR
         "/sumo_networks/taper\"\n"
         "[test]\nramp_lengths_m = [20.0, 60.0]\ndifferentials_m = [-10.0, 0.0]\n"
         "gaps_m = [5.0, 15.0]\nrandom_episodes = 2\n"
         "[train]\nepisodes = 150\ncheckpoint_every = 50\neval_random_episodes = 2\n"
         "progress_interval_s = 0\nfinalists = 1\n[learner]\nreplay_capacity = 5000\n";
  return p;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cell;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) f.push_back(cell);
    rows.push_back(f);
  }
  return rows;
}

TEST(SweepCli, TwoVariantsTwoSeedsTabulateMeansAndCisAndResume) {
  const fs::path out = testing::scratch_path("rampmerge_sweep", "run");
  const std::string cmd = "sweep --config " + tiny_config().string() +
                          " --seeds 1-2 --set learner.algorithm=ddpg,td3 --jobs 2 --out " +
                          out.string();
  const auto r = run_rampmerge(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = csv_rows(slurp(out / "sweep.csv"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0][0], "learner.algorithm=ddpg");
  EXPECT_EQ(rows[0][1], "1");
  EXPECT_EQ(rows[1][1], "2");
  EXPECT_EQ(rows[3][0], "learner.algorithm=td3");
  // each row is its job's best.csv
  const std::string best = slurp(out / "v1_learner.algorithm_td3" / "s2" / "best.csv");
  EXPECT_THAT(best, ::testing::HasSubstr(rows[3][3] + "," + rows[3][4] + ",")) << best;
  // the td3 job's config says so, the ddpg one's not
  EXPECT_THAT(slurp(out / "v1_learner.algorithm_td3" / "s1" / "config.toml"),
              ::testing::HasSubstr("algorithm = \"td3\""));
  EXPECT_THAT(slurp(out / "v0_learner.algorithm_ddpg" / "s1" / "config.toml"),
              ::testing::HasSubstr("algorithm = \"ddpg\""));

  // the ddpg line of sweep.md, computed here from the two collision counts
  const double a = std::stod(rows[0][6]), b = std::stod(rows[1][6]);
  const double mean = (a + b) / 2, hw = 12.706 * std::abs(a - b) / 2;
  char line[200];
  std::snprintf(line, sizeof line, "| learner.algorithm=ddpg | 1, 2 | %.1f ± %.1f [%.1f, %.1f] |",
                mean, hw, mean - hw, mean + hw);
  const std::string md = slurp(out / "sweep.md");
  EXPECT_THAT(md, ::testing::HasSubstr(line)) << md;
  EXPECT_THAT(r.out, ::testing::HasSubstr(line));

  // a second call finds every job done and writes the same table
  const auto again = run_rampmerge(cmd);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.err, ::testing::HasSubstr("0 to run here")) << again.err;
  EXPECT_EQ(slurp(out / "sweep.md"), md);
}

// --minutes: every job trains for that wall time; sweep.csv gives the episodes each reached, which
// is what the job's own config.toml now says.
TEST(SweepCli, AMinutesBudgetEndsEachJobAndTheTableSaysWhere) {
  const fs::path out = testing::scratch_path("rampmerge_sweep", "minutes");
  const auto r =
      run_rampmerge("sweep --config " + tiny_config().string() +
                    " --seeds 1 --episodes 1000000 --minutes 0.03 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = csv_rows(slurp(out / "sweep.csv"));
  ASSERT_EQ(rows.size(), 1u);
  const long n = std::stol(rows[0][2]);
  EXPECT_GT(n, 0);
  EXPECT_LT(n, 1000000);
  EXPECT_THAT(slurp(out / "v0" / "s1" / "config.toml"),
              ::testing::HasSubstr("\nepisodes = " + std::to_string(n) + "  #"));
  EXPECT_TRUE(fs::is_regular_file(out / "v0" / "s1" / "time_budget.json"));
}

TEST(SweepCli, BadInputIsRefusedWithItsName) {
  const fs::path out = testing::scratch_path("rampmerge_sweep", "bad");
  const std::string base = "sweep --config " + tiny_config().string() + " --out " + out.string();
  const auto k = run_rampmerge(base + " --set learner.gama=0.9,0.95");
  EXPECT_EQ(k.exit_code, 1);
  EXPECT_THAT(k.err, ::testing::HasSubstr("unknown key 'learner.gama'")) << k.err;
  const auto s = run_rampmerge(base + " --seeds 1-x");
  EXPECT_EQ(s.exit_code, 2);  // a bad command line
  EXPECT_THAT(s.err, ::testing::HasSubstr("--seeds '1-x'")) << s.err;
  const auto v = run_rampmerge(base + " --set learner.gamma=2");
  EXPECT_EQ(v.exit_code, 1);
  EXPECT_THAT(v.err, ::testing::HasSubstr("learner.gamma")) << v.err;
}

}  // namespace
}  // namespace rampmerge
