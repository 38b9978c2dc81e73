#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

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
  std::printf("best%s: %s (episode %lld): %lld collisions, %lld stalls in %lld episodes on %lld cells, excess %lld\n",
              how, best.checkpoint.c_str(), static_cast<long long>(best.episode),
              static_cast<long long>(best.collisions), static_cast<long long>(best.stalls),
              static_cast<long long>(best.episodes), static_cast<long long>(best.cells),
              static_cast<long long>(best.excess));
  std::fflush(stdout);
}

int run_select(const SelectArgs& a) {
  const fs::path dir = a.run_dir;
  std::error_code ec;
  if (!fs::exists(dir / "config.toml", ec)) {
    throw IoError("'" + dir.string() + "' is not a training run folder (no config.toml)");
  }
  const config::Config cfg = config::load_config(dir / "config.toml");
  // the run's own share of the grid; a run trained without scoring is scored on the whole grid
  double fraction = a.fraction.value_or(cfg.train.eval_grid_fraction);
  if (!(fraction > 0.0)) fraction = 1.0;
  const auto cells = evaluation::evaluation_cells(scenario::test_grid(cfg.test).size(), fraction);
  if (cells.empty()) throw ConfigError((dir / "config.toml").string() + ": the test grid is empty");
  const auto rule = evaluation::selection_rule(cfg);
  evaluation::RunSelection sel(cfg, dir, cells, cfg.train.eval_random_episodes, rule);
  const int finalists = a.finalists.value_or(cfg.train.finalists);
  // train.keep_checkpoints, never fewer than the finalists
  const int keep = cfg.train.keep_checkpoints > 0 ? std::max(cfg.train.keep_checkpoints, finalists) : 0;

  // SUMO starts only if there is something to score
  std::optional<World> world;
  auto score = [&](const fs::path& c) {
    if (!world) world.emplace(make_world(cfg));
    const auto r = sel.score(*world->env, c);
    spdlog::info("select: checkpoint {}: {} collisions, {} stalls in {} episodes on {} cells (excess {})", r.episode,
                 r.collisions, r.stalls, r.episodes, r.cells, r.excess);
    sel.prune(keep);
  };
  // --follow: the training run's scorer; it names each checkpoint as it is written
  if (a.follow) {
    std::string line;
    while (std::getline(std::cin, line)) {
      if (!line.empty()) score(dir / "checkpoints" / line);
    }
  }
  const auto todo = sel.unscored();
  spdlog::info("select: {} checkpoints scored in '{}', {} to test on {} cells", sel.rows().size(), dir.string(),
               todo.size(), cells.size());
  if (!todo.empty()) {
    Progress progress("select", int64_t(todo.size()), cfg.train.progress_interval_s);
    int64_t n = 0;
    for (const auto& c : todo) {
      score(c);
      progress.update(++n, c.filename().string());
    }
    progress.finish();
  }
  if (sel.rows().empty()) throw IoError("'" + (dir / "checkpoints").string() + "' holds no checkpoint to select from");
  const auto best = sel.publish();
  print_best(best, "");
  std::printf("wrote %s and %s\n", (dir / "selection.csv").c_str(), (dir / "best.ckpt").c_str());

  if (finalists > 0) {
    world.reset();  // the finalists' tests run in worker processes
    Progress progress("finalists", 0, cfg.train.progress_interval_s);
    const auto final_best = evaluation::select_finalists(
        cfg, dir, sel.rows(), finalists, rule, a.jobs,
        [&](int64_t done, int64_t total) { progress.update(done, "of " + std::to_string(total)); });
    progress.finish();
    print_best(final_best, " of the finalists");
    std::printf("wrote %s and %s\n", (dir / "finalists.csv").c_str(), (dir / "best.ckpt").c_str());
  }
  if (const int removed = sel.prune(keep); removed > 0) {
    spdlog::info("select: removed {} periodic checkpoints beyond the {} best and the newest (train.keep_checkpoints)",
                 removed, keep);
  }
  return 0;
}

}  // namespace

void add_select(CLI::App& app, std::function<int()>& run) {
  auto a = std::make_shared<SelectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "select",
      "Best-controller selection: test every checkpoint of a run not tested yet and pick the best (among those "
      "stalling in at most select.max_stall_fraction of the episodes, the fewest collisions; then the lowest "
      "excess over the best achievable; then the earliest); writes RUN_DIR/selection.csv and RUN_DIR/best.ckpt");
  cmd->add_option("run_dir", a->run_dir, "Training run folder")->required();
  cmd->add_option("--fraction", a->fraction,
                  "Share of the standard grid to test on (default: the run's train.eval_grid_fraction, or 1)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--finalists", a->finalists,
                  "Then re-test the K best on the full standard test (test.random_episodes per cell) and "
                  "pick among them instead; writes RUN_DIR/finalists.csv (default: the run's train.finalists)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--jobs", a->jobs, "Worker processes for the finalists' tests, one SUMO each")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--follow", a->follow,
                "internal: score the checkpoints named on stdin as they come (the training run's scorer)")
      ->group("");
  cmd->callback([&run, a] { run = [a] { return run_select(*a); }; });
}

}  // namespace rampmerge::app
