// `rampmerge train` as a user runs it: files, resume after SIGKILL and Ctrl-C, determinism.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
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

// A three-vehicle config that trains quickly: no progress lines, no checkpoint scoring, cheap
// scoring and no finalists or pruning unless `extra` sets them; `extra` goes into its [train]
// table, or opens other tables.
fs::path quick_config(const std::string& extra = "") {
  static int n = 0;
  const fs::path p = temp("config" + std::to_string(n++) + ".toml");
  std::string train;
  for (const std::string d :
       {"progress_interval_s = 0.0", "eval_grid_fraction = 0.0", "eval_random_episodes = 2",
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

// After --resume the progress line counts the episodes of the whole run, and its rate only
// this call's: a run resumed after 4 of 7 episodes reads 5/7, never 1/7.
TEST(TrainCli, ProgressAfterResumeCountsTheWholeRun) {
  const std::string cfg = quick_config("progress_interval_s = 0.000001\n").string();
  const fs::path run = temp("progress");
  const auto first = run_rampmerge("train --config " + cfg + " --episodes 4 --out " + run.string());
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_THAT(first.err, ::testing::HasSubstr("train 1/4 (25.0%)")) << first.err;
  EXPECT_THAT(first.err, ::testing::HasSubstr("train 4/4 (100.0%)")) << first.err;
  const auto resumed = run_rampmerge("train --resume --episodes 7 --out " + run.string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_THAT(resumed.err, ::testing::HasSubstr("train 5/7 (71.4%)")) << resumed.err;
  EXPECT_THAT(resumed.err, ::testing::HasSubstr("train 7/7 (100.0%)")) << resumed.err;
  EXPECT_THAT(resumed.err, ::testing::Not(::testing::HasSubstr("train 1/7"))) << resumed.err;
}

// --minutes: the run ends after the episode in progress once the budget is spent, and is then the
// run `--episodes N` gives for the N it reached; a resumed run keeps the budget and its spending.
TEST(TrainCli, ATimeBudgetEndsTheRunAsItsEpisodeCountWould) {
  const std::string cfg = quick_config().string();
  const fs::path timed = temp("timed"), counted = temp("counted");
  const auto r = run_rampmerge("train --config " + cfg + " --out " + timed.string() +
                               " --episodes 1000000 --checkpoint-every 200 --minutes 0.05");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("time budget spent after episode")) << r.err;
  const std::string metrics = slurp(timed / "metrics.csv");
  const int n = count_lines(metrics) - 1;
  ASSERT_GT(n, 0);
  ASSERT_LT(n, 1000000);
  EXPECT_THAT(slurp(timed / "config.toml"),
              ::testing::HasSubstr("\nepisodes = " + std::to_string(n) + "  #"));
  EXPECT_THAT(slurp(timed / "time_budget.json"), ::testing::HasSubstr("{\"minutes\": 0.05, "));
  const fs::path last = training::RunFolder::open(timed).checkpoint_file(n);
  ASSERT_TRUE(fs::is_regular_file(last)) << last;

  const auto c = run_rampmerge("train --config " + cfg + " --out " + counted.string() +
                               " --episodes " + std::to_string(n) + " --checkpoint-every 200");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(slurp(counted / "metrics.csv"), metrics);
  EXPECT_EQ(slurp(counted / "config.toml"), slurp(timed / "config.toml"));
  EXPECT_EQ(slurp(training::RunFolder::open(counted).checkpoint_file(n)), slurp(last));

  // resuming the finished run trains nothing more
  const auto again = run_rampmerge("train --out " + timed.string() + " --resume");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(slurp(timed / "metrics.csv"), metrics);
  // a corrupt budget file is refused, naming it
  std::ofstream(timed / "time_budget.json") << "{\"minutes\": -1}";
  const auto bad = run_rampmerge("train --out " + timed.string() + " --resume");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, ::testing::HasSubstr("time_budget.json")) << bad.err;
  EXPECT_EQ(
      run_rampmerge("train --config " + cfg + " --out " + temp("zero").string() + " --minutes 0")
          .exit_code,
      2);
}

TEST(TrainCli, CtrlCWritesACheckpointAndResumeContinues) {
  const std::string cfg = quick_config().string();
  const fs::path straight = temp("int_straight"), stopped = temp("int_stopped");
  const std::string common = " --episodes 3000 --checkpoint-every 1000";
  ASSERT_EQ(
      run_rampmerge("train --config " + cfg + " --out " + straight.string() + common).exit_code, 0);
  const pid_t pid = spawn("train --config " + cfg + " --out " + stopped.string() + common);
  // the handler is in place once episodes are being written (metrics.csv alone comes before SUMO
  // starts, which takes over a second on a loaded machine)
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (count_lines(fs::exists(stopped / "metrics.csv") ? slurp(stopped / "metrics.csv") : "") <
             2 &&
         std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GE(count_lines(slurp(stopped / "metrics.csv")), 2) << "no episode within 120 s";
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

// A small test grid for the runs below: 2 x 2 x 2 cells, 2 random episodes each.
constexpr const char* kSmallGrid =
    "[test]\ngaps_m = [5.0, 25.0]\nramp_lengths_m = [30.0, 100.0]\ndifferentials_m = [-10.0, 5.0]\n"
    "random_episodes = 2\n";

// The previous action in the state (observation.include_previous_action) through train (its
// checkpoints scored by the standard test), test and replay; a checkpoint trained with it is
// refused by a config without it, naming the file.
TEST(TrainCli, ThePreviousActionTrainsTestsAndReplays) {
  const std::string prev = "eval_grid_fraction = 1.0\nfinalists = 1\n" + std::string(kSmallGrid) +
                           "[observation]\ninclude_previous_action = \"both\"\n";
  const fs::path out = temp("prev_action");
  const auto r = run_rampmerge("train --config " + quick_config(prev).string() + " --out " +
                               out.string() + " --episodes 200 --checkpoint-every 100");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "best.ckpt")) << r.err;
  EXPECT_EQ(count_lines(slurp(out / "selection.csv")), 3);  // header + 2 scored checkpoints
  EXPECT_TRUE(agent::CheckpointFile::read(out / "best.ckpt").has_section("observation"));

  // the standard test with its own config, capturing every episode, and a replay of one
  const fs::path test_dir = temp("prev_action_test"), caps = temp("prev_action_caps");
  const auto t =
      run_rampmerge("test --config " + (out / "config.toml").string() +
                    " --ego checkpoint:" + (out / "best.ckpt").string() + " --out " +
                    test_dir.string() + " --capture " + caps.string() + " --capture-all --no-fcd");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_THAT(slurp(test_dir / "collisions.csv"), ::testing::HasSubstr(",reactive,"));
  std::vector<fs::path> captures;
  for (const auto& e : fs::directory_iterator(caps)) captures.push_back(e.path());
  ASSERT_FALSE(captures.empty());
  const auto rp = run_rampmerge("replay " + captures.front().string());
  EXPECT_EQ(rp.exit_code, 0) << rp.out << rp.err;

  // a config without the previous action refuses the checkpoint, naming it
  const auto bad = run_rampmerge("test --config " + quick_config(kSmallGrid).string() +
                                 " --ego checkpoint:" + (out / "best.ckpt").string() + " --out " +
                                 temp("prev_action_bad").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, ::testing::HasSubstr((out / "best.ckpt").string())) << bad.err;
  EXPECT_THAT(bad.err, ::testing::HasSubstr("trained with the previous action")) << bad.err;
}

// Domain randomization of the ego's limits (sampling.ego_a_min_mps2 / ego_a_max_mps2) through
// train: a captured training episode records the episode's drawn limits and replays to the
// captured positions; the default run records none.
TEST(TrainCli, DrawnEgoLimitsAreCapturedAndReplay) {
  const std::string drawn =
      "capture_every = 20\n[sampling]\nego_a_min_mps2 = [-4.0, -2.0]\n"
      "ego_a_max_mps2 = [1.0, 3.0]\n";
  const fs::path out = temp("drawn_limits"), caps = temp("drawn_limits_caps");
  const auto r =
      run_rampmerge("train --config " + quick_config(drawn).string() + " --out " + out.string() +
                    " --episodes 40 --capture " + caps.string() + " --no-fcd");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> headers;
  for (const char* f : {"train_000019.capture", "train_000039.capture"}) {
    ASSERT_TRUE(fs::exists(caps / f)) << f;
    const std::string text = slurp(caps / f);
    headers.push_back(text.substr(0, text.find('\n')));
    EXPECT_THAT(headers.back(), ::testing::HasSubstr("\"ego_limits\"")) << f;
    const auto rp = run_rampmerge("replay " + (caps / f).string());
    EXPECT_EQ(rp.exit_code, 0) << rp.out << rp.err;
  }
  const auto limits = [](const std::string& h) { return h.substr(h.find("\"ego_limits\"")); };
  EXPECT_NE(limits(headers[0]).substr(0, 80), limits(headers[1]).substr(0, 80));
}

// `rampmerge inspect` on a trained checkpoint: one JSON object with both networks, the teacher's
// transitions in the merge network's replay only; a damaged checkpoint is refused naming it.
TEST(TrainCli, InspectReadsATrainedCheckpoint) {
  const fs::path out = temp("inspected");
  const auto r = run_rampmerge("train --config " + quick_config("demo_fraction = 0.3\n").string() +
                               " --out " + out.string() + " --episodes 60 --checkpoint-every 60");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path ckpt = out / "checkpoints" / "ckpt_0000000060.ckpt";
  const auto i = run_rampmerge("inspect " + ckpt.string() + " --json");
  ASSERT_EQ(i.exit_code, 0) << i.err;
  const auto j = nlohmann::json::parse(i.out);  // throws if stdout holds anything else
  ASSERT_TRUE(j["networks"].contains("merge") && j["networks"].contains("traffic")) << i.out;
  const auto& merge = j["networks"]["merge"];
  const auto& traffic = j["networks"]["traffic"];
  EXPECT_EQ(merge["inputs"], 6);  // the three-vehicle merge state
  EXPECT_EQ(traffic["inputs"], 5);
  EXPECT_GT(merge["transitions"].get<int>(), 0);
  EXPECT_GT(merge["demonstrations"].get<int>(), 0);
  EXPECT_LT(merge["demonstrations"].get<int>(), merge["transitions"].get<int>());
  EXPECT_EQ(traffic["demonstrations"], 0);  // the teacher drives only the merge vehicles
  EXPECT_GT(merge["updates"].get<int>(), 0);
  for (const char* k : {"coast_share", "demo_coast_share", "q_filter_pass", "return_filter_pass",
                        "actor_at_min_share", "actor_at_max_share"}) {
    EXPECT_GE(merge[k].get<double>(), 0.0) << k;
    EXPECT_LE(merge[k].get<double>(), 1.0) << k;
  }
  // one network at a time, as text; only the merge network has the cloning filters' line
  const auto m = run_rampmerge("inspect " + ckpt.string() + " --network merge");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_THAT(m.out, ::testing::HasSubstr("merge network (6 inputs)"));
  EXPECT_THAT(m.out, ::testing::HasSubstr("behaviour cloning's filters over the demonstrations"));
  EXPECT_THAT(m.out, ::testing::Not(::testing::HasSubstr("traffic network")));
  const auto t = run_rampmerge("inspect " + ckpt.string() + " --network traffic");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_THAT(t.out, ::testing::HasSubstr("traffic network (5 inputs)"));
  EXPECT_THAT(t.out, ::testing::Not(::testing::HasSubstr("merge network")));
  EXPECT_THAT(t.out, ::testing::Not(::testing::HasSubstr("behaviour cloning")));
  // a truncated copy
  const fs::path cut = temp("cut.ckpt");
  const std::string bytes = slurp(ckpt);
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const auto c = run_rampmerge("inspect " + cut.string());
  EXPECT_NE(c.exit_code, 0);
  EXPECT_THAT(c.err, ::testing::HasSubstr(cut.string())) << c.err;
  EXPECT_TRUE(c.out.empty()) << c.out;
}

}  // namespace
}  // namespace rampmerge
