#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/error.hpp"
#include "evaluation/run_selection.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::app {

namespace {

namespace fs = std::filesystem;

struct SelectArgs {
  std::string run_dir;
  std::optional<double> fraction;
  std::optional<int> finalists;
  int jobs = 1;
  bool follow = false;
};

void print_best(const evaluation::SelectionRow& best, const char* how) {
  std::printf(
      "best%s: %s (episode %lld): %lld collisions, %lld stalls in %lld episodes on %lld cells, "
      "excess %lld\n",
      how, best.checkpoint.c_str(), static_cast<long long>(best.episode),
      static_cast<long long>(best.collisions), static_cast<long long>(best.stalls),
      static_cast<long long>(best.episodes), static_cast<long long>(best.cells),
      static_cast<long long>(best.excess));
  std::fflush(stdout);
}

int run_select(const SelectArgs& a) {
  const evaluation::SelectRequest req{a.run_dir, a.fraction, a.finalists, a.jobs,
                                      a.follow ? &std::cin : nullptr};
  const auto out = evaluation::select_run(req, [](const evaluation::SelectionRow& r) {
    spdlog::info(
        "select: checkpoint {}: {} collisions, {} stalls in {} episodes on {} cells (excess {})",
        r.episode, r.collisions, r.stalls, r.episodes, r.cells, r.excess);
  });
  const fs::path dir = a.run_dir;
  print_best(out.best, "");
  std::printf("wrote %s and %s\n", (dir / "selection.csv").c_str(), (dir / "best.ckpt").c_str());
  if (out.best_finalist) {
    print_best(*out.best_finalist, " of the finalists");
    std::printf("wrote %s and %s\n", (dir / "finalists.csv").c_str(), (dir / "best.ckpt").c_str());
  }
  if (out.removed > 0) {
    spdlog::info("select: removed {} periodic checkpoints beyond the best (train.keep_checkpoints)",
                 out.removed);
  }
  return 0;
}

}  // namespace

void add_select(CLI::App& app, std::function<int()>& run) {
  auto a = std::make_shared<SelectArgs>();
  CLI::App* cmd = app.add_subcommand("select",
                                     "Best-controller selection: test every checkpoint of a run "
                                     "not tested yet and pick the best (among those "
                                     "stalling in at most select.max_stall_fraction of the "
                                     "episodes, the fewest collisions; then the lowest "
                                     "excess over the best achievable; then the earliest); writes "
                                     "RUN_DIR/selection.csv and RUN_DIR/best.ckpt");
  cmd->add_option("run_dir", a->run_dir, "Training run folder")->required();
  cmd->add_option("--fraction", a->fraction,
                  "Share of the standard grid to test on (default: the run's "
                  "train.eval_grid_fraction, or 1)")
      ->check(finite_number())
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option(
         "--finalists", a->finalists,
         "Then re-test the K best on the full standard test (test.random_episodes per cell) and "
         "pick among them instead; writes RUN_DIR/finalists.csv (default: the run's "
         "train.finalists)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--jobs", a->jobs, "Worker processes for the finalists' tests, one SUMO each")
      ->check(CLI::Range(1, 256));
  cmd->add_flag(
         "--follow", a->follow,
         "internal: score the checkpoints named on stdin as they come (the training run's scorer)")
      ->group("");
  cmd->callback([&run, a] { run = [a] { return run_select(*a); }; });
}

}  // namespace rampmerge::app
