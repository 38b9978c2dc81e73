// `rampmerge train` as a user runs it: files, resume after SIGKILL and Ctrl-C, determinism.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "agent/checkpoint.hpp"
#include "run_command.hpp"
#include "scratch.hpp"
#include "training/run_folder.hpp"

namespace rampmerge {
namespace {

namespace fs = std::filesystem;
using testing::run_rampmerge;
using testing::slurp;

fs::path temp(const std::string& name) { return testing::scratch_path("rampmerge_train", name); }

// A three-vehicle config that trains quickly: no checkpoint scoring, cheap scoring and no
// finalists or pruning unless `extra` sets them; `extra` goes into its [train] table, or opens
// other tables.
fs::path quick_config(const std::string& extra = "") {
  static int n = 0;
  const fs::path p = temp("config" + std::to_string(n++) + ".toml");
  std::string train = "progress_interval_s = 0.0\n";
  for (const std::string d : {"eval_grid_fraction = 0.0", "eval_random_episodes = 2",
                              "finalists = 0", "keep_checkpoints = 0"}) {
    if (extra.find(d.substr(0, d.find(' ')) + " =") == std::string::npos) train += d + "\n";
  }
  std::ofstream(p)
      << "seed = 3\n[scene]\nkind = \"three_vehicle\"\nnetwork = \"" RAMPMERGE_SOURCE_DIR
         "/sumo_networks/taper\"\n[train]\n"
      << train << extra;
  return p;
}

int count_lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

TEST(TrainCli, ShortRunWritesEveryFile) {
  const fs::path out = temp("short");
  const auto r = run_rampmerge("train --config " + quick_config().string() + " --out " +
                               out.string() + " --episodes 300 --checkpoint-every 100");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f :
       {"config.toml", "run.json", "metrics.csv", "resume.ckpt", "checkpoints/ckpt_0000000100.ckpt",
        "checkpoints/ckpt_0000000200.ckpt", "checkpoints/ckpt_0000000300.ckpt"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  }
  const std::string metrics = slurp(out / "metrics.csv");
  EXPECT_EQ(metrics.substr(0, metrics.find('\n')), training::kMetricsHeader);
  EXPECT_EQ(count_lines(metrics), 301);
  const std::string run = slurp(out / "run.json");
  EXPECT_THAT(run, ::testing::HasSubstr("\"sumo_version\": \"SUMO 1.15")) << run;
  EXPECT_THAT(run, ::testing::HasSubstr("\"git_sha\""));
  // the resolved config loads back
  EXPECT_EQ(run_rampmerge("config --check " + (out / "config.toml").string()).exit_code, 0);
  // a second fresh run into the same folder is refused
  const auto again = run_rampmerge("train --config " + quick_config().string() + " --out " +
                                   out.string() + " --episodes 10");
  EXPECT_NE(again.exit_code, 0);
  EXPECT_THAT(again.err, ::testing::HasSubstr("--resume")) << again.err;
}

// Training with `sumo` traffic (issue 18 item 6): half the traffic SUMO's drivers, and the
// checkpoints scored on a test with a `sumo` row (in the scorer's process too).
TEST(TrainCli, TrainsWithSumoTrafficAndScoresOnASumoRow) {
  const fs::path out = temp("sumo");
  const auto r = run_rampmerge(
      "train --config " +
      quick_config("eval_grid_fraction = 0.02\n[sampling]\ntraffic_policies = [\"sumo\", "
                   "\"constant\"]\n[test]\ntraffic_policies = [\"constant\", \"sumo\"]\n")
          .string() +
      " --out " + out.string() + " --episodes 200 --checkpoint-every 100");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_lines(slurp(out / "metrics.csv")), 201);
  const std::string selection = slurp(out / "selection.csv");
  EXPECT_EQ(count_lines(selection), 3) << selection;  // the header and two scored checkpoints
  EXPECT_THAT(slurp(out / "config.toml"), ::testing::HasSubstr("\"sumo\""));
}

TEST(TrainCli, SameSeedSameMetrics) {
  const fs::path a = temp("seed_a"), b = temp("seed_b"), c = temp("seed_c");
  const std::string cfg = quick_config().string();
  ASSERT_EQ(
      run_rampmerge("train --config " + cfg + " --out " + a.string() + " --episodes 150").exit_code,
      0);
  ASSERT_EQ(
      run_rampmerge("train --config " + cfg + " --out " + b.string() + " --episodes 150").exit_code,
      0);
  ASSERT_EQ(
      run_rampmerge("train --config " + cfg + " --out " + c.string() + " --episodes 150 --seed 4")
          .exit_code,
      0);
  EXPECT_EQ(slurp(a / "metrics.csv"), slurp(b / "metrics.csv"));
  EXPECT_EQ(slurp(a / "resume.ckpt"), slurp(b / "resume.ckpt"));
  EXPECT_NE(slurp(a / "metrics.csv"), slurp(c / "metrics.csv"));
}

// Starts `rampmerge args` in the background and returns its pid.
pid_t spawn(const std::string& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd = "exec '" + testing::rampmerge_bin() + "' " + args + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

bool wait_for(const fs::path& file, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (fs::exists(file)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(TrainCli, KilledRunResumesToTheSameWeights) {
  const std::string cfg = quick_config().string();
  const fs::path straight = temp("straight"), killed = temp("killed");
  const std::string common = " --episodes 3000 --checkpoint-every 500";
  ASSERT_EQ(
      run_rampmerge("train --config " + cfg + " --out " + straight.string() + common).exit_code, 0);

  const pid_t pid = spawn("train --config " + cfg + " --out " + killed.string() + common);
  ASSERT_TRUE(wait_for(killed / "checkpoints" / "ckpt_0000001000.ckpt", 120.0));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  EXPECT_FALSE(fs::exists(killed / "checkpoints" / "ckpt_0000003000.ckpt"));

  const auto r = run_rampmerge("train --out " + killed.string() + " --resume --episodes 3000");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("resuming")) << r.err;
  EXPECT_EQ(slurp(straight / "resume.ckpt"), slurp(killed / "resume.ckpt"));
  EXPECT_EQ(slurp(straight / "checkpoints" / "ckpt_0000003000.ckpt"),
            slurp(killed / "checkpoints" / "ckpt_0000003000.ckpt"));
  EXPECT_EQ(slurp(straight / "metrics.csv"), slurp(killed / "metrics.csv"));
}

TEST(TrainCli, CtrlCWritesACheckpointAndResumeContinues) {
  const std::string cfg = quick_config().string();
  const fs::path straight = temp("int_straight"), stopped = temp("int_stopped");
  const std::string common = " --episodes 3000 --checkpoint-every 1000";
  ASSERT_EQ(
      run_rampmerge("train --config " + cfg + " --out " + straight.string() + common).exit_code, 0);
  const pid_t pid = spawn("train --config " + cfg + " --out " + stopped.string() + common);
  ASSERT_TRUE(wait_for(stopped / "metrics.csv", 60.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 130) << "the run should stop on SIGINT with exit code 130";
  const auto ckpt = agent::CheckpointFile::read(stopped / "resume.ckpt");  // readable, complete
  EXPECT_TRUE(ckpt.has_section("merge_agent"));
  const auto r = run_rampmerge("train --out " + stopped.string() + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(straight / "resume.ckpt"), slurp(stopped / "resume.ckpt"));
  EXPECT_EQ(slurp(straight / "metrics.csv"), slurp(stopped / "metrics.csv"));
}

TEST(TrainCli, BadValuesAreRefusedBeforeTrainingStarts) {
  const fs::path out = temp("bad");
  const auto r =
      run_rampmerge("train --config " + quick_config("[learner]\nbatch_size = 0\n").string() +
                    " --out " + out.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, ::testing::HasSubstr("learner.batch_size")) << r.err;
  EXPECT_FALSE(fs::exists(out / "metrics.csv"));
  const auto h =
      run_rampmerge("train --config " + quick_config("[learner]\nhidden = []\n").string() +
                    " --out " + out.string());
  EXPECT_NE(h.exit_code, 0);
  EXPECT_THAT(h.err, ::testing::HasSubstr("learner.hidden")) << h.err;
  const auto n = run_rampmerge("train --out " + temp("nothing").string() + " --resume");
  EXPECT_NE(n.exit_code, 0);
  EXPECT_THAT(n.err, ::testing::HasSubstr("no training run")) << n.err;
  const auto e = run_rampmerge("train --config " + quick_config().string() + " --out " +
                               out.string() + " --episodes 0");
  EXPECT_NE(e.exit_code, 0);
}

TEST(TrainCli, ScoresCheckpointsAndSelectPicksTheBest) {
  // a run that scores each checkpoint on 3% of the grid as it trains
  const fs::path out = temp("scored");
  const auto r =
      run_rampmerge("train --config " + quick_config("eval_grid_fraction = 0.03\n").string() +
                    " --out " + out.string() + " --episodes 300 --checkpoint-every 100");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "selection.csv")) << r.err;
  ASSERT_TRUE(fs::exists(out / "best.ckpt"));
  const std::string sel = slurp(out / "selection.csv");
  EXPECT_EQ(count_lines(sel), 4) << sel;  // header + 3 checkpoints
  // select has nothing left to test and keeps the same choice; the best is one of the checkpoints
  const auto s = run_rampmerge("select " + out.string());
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_THAT(s.err, ::testing::HasSubstr("0 to test")) << s.err;
  EXPECT_EQ(slurp(out / "selection.csv"), sel);
  const std::string best = slurp(out / "best.ckpt");
  bool found = false;
  for (const char* c : {"ckpt_0000000100.ckpt", "ckpt_0000000200.ckpt", "ckpt_0000000300.ckpt"}) {
    found |= slurp(out / "checkpoints" / c) == best;
  }
  EXPECT_TRUE(found);
  // the best controller runs in the standard test, with its own traffic network as reactive traffic
  const fs::path test_dir = temp("best_test");
  const auto t = run_rampmerge("test --config " + (out / "config.toml").string() +
                               " --ego checkpoint:" + (out / "best.ckpt").string() + " --out " +
                               test_dir.string());
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_THAT(slurp(test_dir / "collisions.csv"), ::testing::HasSubstr(",reactive,"));
}

TEST(TrainCli, SelectTestsCheckpointsOfAnUnscoredRun) {
  const fs::path out = temp("unscored");
  ASSERT_EQ(run_rampmerge("train --config " + quick_config().string() + " --out " + out.string() +
                          " --episodes 200 --checkpoint-every 100")
                .exit_code,
            0);
  EXPECT_FALSE(fs::exists(out / "selection.csv"));
  const auto s = run_rampmerge("select " + out.string() + " --fraction 0.02");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_THAT(s.err, ::testing::HasSubstr("2 to test")) << s.err;
  EXPECT_EQ(count_lines(slurp(out / "selection.csv")), 3);
  EXPECT_TRUE(fs::exists(out / "best.ckpt"));
  // finalists: the best one re-tested on the full standard test decides; a second call re-uses it
  const auto f = run_rampmerge("select " + out.string() + " --fraction 0.02 --finalists 1");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_THAT(f.err, ::testing::HasSubstr("1 to re-test on the full standard test")) << f.err;
  const std::string fin = slurp(out / "finalists.csv");
  ASSERT_EQ(count_lines(fin), 2) << fin;
  const std::string row = fin.substr(fin.find('\n') + 1);
  const std::string name = row.substr(0, row.find(','));
  EXPECT_EQ(slurp(out / "checkpoints" / name), slurp(out / "best.ckpt"));
  // every cell (648), 1 constant + 20 random + 1 reactive episodes each
  EXPECT_THAT(row, ::testing::HasSubstr(",648,14256,")) << row;
  const auto again = run_rampmerge("select " + out.string() + " --fraction 0.02 --finalists 1");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.err, ::testing::HasSubstr("0 to re-test on the full standard test"))
      << again.err;
  EXPECT_EQ(slurp(out / "finalists.csv"), fin);
  EXPECT_NE(run_rampmerge("select " + out.string() + " --finalists -1").exit_code, 0);
  // bad input
  const auto n = run_rampmerge("select " + temp("not_a_run").string());
  EXPECT_NE(n.exit_code, 0);
  EXPECT_THAT(n.err, ::testing::HasSubstr("not a training run")) << n.err;
}

// The checkpoint scorer works beside training in a process of its own, and the finalists run
// at the end of train: best.ckpt of the run is already the finalists' winner. Nothing of it
// depends on timing: the same seed gives the same files.
TEST(TrainCli, FinalistsRunInsideTrainAndTheTwoProcessRunReproducesItself) {
  const std::string extra = "eval_grid_fraction = 0.03\nfinalists = 2\nkeep_checkpoints = 2\n";
  std::vector<fs::path> runs{temp("twocore_a"), temp("twocore_b")};
  for (const auto& out : runs) {
    const auto r = run_rampmerge("train --config " + quick_config(extra).string() + " --out " +
                                 out.string() + " --episodes 400 --checkpoint-every 100");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.err, ::testing::HasSubstr("finalists: 2 of the best, 2 to re-test")) << r.err;
  }
  for (const char* f :
       {"metrics.csv", "selection.csv", "finalists.csv", "best.ckpt", "resume.ckpt"}) {
    ASSERT_TRUE(fs::exists(runs[0] / f)) << f;
    EXPECT_EQ(slurp(runs[0] / f), slurp(runs[1] / f)) << f;
  }
  // every checkpoint was scored; only the 2 best and the newest are kept
  EXPECT_EQ(count_lines(slurp(runs[0] / "selection.csv")), 5);
  const std::string fin = slurp(runs[0] / "finalists.csv");
  ASSERT_EQ(count_lines(fin), 3) << fin;
  int kept = 0;
  for (const auto& e : fs::directory_iterator(runs[0] / "checkpoints"))
    kept += e.path().extension() == ".ckpt";
  EXPECT_LE(kept, 3);
  EXPECT_TRUE(fs::exists(runs[0] / "checkpoints" / "ckpt_0000000400.ckpt"));
  // the winner is the finalist the finalists.csv rule picks, and best.ckpt is its file; best.csv
  // is its finalists.csv row
  bool found = false;
  for (const auto& e : fs::directory_iterator(runs[0] / "checkpoints")) {
    found |= slurp(e.path()) == slurp(runs[0] / "best.ckpt") &&
             fin.find(e.path().filename().string()) != std::string::npos;
  }
  EXPECT_TRUE(found);
  const std::string best = slurp(runs[0] / "best.csv");
  ASSERT_EQ(count_lines(best), 2) << best;
  const std::string best_row = best.substr(best.find('\n') + 1);
  EXPECT_NE(fin.find(best_row), std::string::npos) << best_row;
  EXPECT_EQ(slurp(runs[0] / "checkpoints" / best_row.substr(0, best_row.find(','))),
            slurp(runs[0] / "best.ckpt"));
}

TEST(TrainCli, CapturesEveryNthEpisode) {
  const fs::path out = temp("captured"), caps = temp("captures");
  const auto r =
      run_rampmerge("train --config " + quick_config("capture_every = 40\n").string() + " --out " +
                    out.string() + " --episodes 120 --capture " + caps.string() + " --no-fcd");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"train_000039.capture", "train_000079.capture", "train_000119.capture"}) {
    EXPECT_TRUE(fs::exists(caps / f)) << f;
    const auto rp = run_rampmerge("replay " + (caps / f).string());
    EXPECT_EQ(rp.exit_code, 0) << rp.out << rp.err;
  }
  EXPECT_FALSE(fs::exists(caps / "train_000038.capture"));
}

}  // namespace
}  // namespace rampmerge
