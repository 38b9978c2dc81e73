#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/error.hpp"
#include "evaluation/selection.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::app {

namespace {

namespace fs = std::filesystem;

struct SelectArgs {
  std::string run_dir;
  std::optional<double> fraction;
  int finalists = 0;
};

void print_best(const evaluation::SelectionRow& best, const char* how) {
  std::printf("best%s: %s (episode %lld): %lld collisions, %lld stalls in %lld episodes on %lld cells, excess %lld\n",
              how, best.checkpoint.c_str(), static_cast<long long>(best.episode),
              static_cast<long long>(best.collisions), static_cast<long long>(best.stalls),
              static_cast<long long>(best.episodes), static_cast<long long>(best.cells),
              static_cast<long long>(best.excess));
}

int run_select(const SelectArgs& a) {
  const fs::path dir = a.run_dir;
  std::error_code ec;
  if (!fs::exists(dir / "config.toml", ec)) {
    throw IoError("'" + dir.string() + "' is not a training run folder (no config.toml)");
  }
  config::Config cfg = config::load_config(dir / "config.toml");
  // the run's own share of the grid; a run trained without scoring is scored on the whole grid
  double fraction = a.fraction.value_or(cfg.train.eval_grid_fraction);
  if (!(fraction > 0.0)) fraction = 1.0;
  const auto cells = evaluation::evaluation_cells(scenario::test_grid(cfg.test).size(), fraction);
  if (cells.empty()) throw ConfigError((dir / "config.toml").string() + ": the test grid is empty");

  std::vector<fs::path> checkpoints;
  for (const auto& e : fs::directory_iterator(dir / "checkpoints", ec)) {
    if (evaluation::checkpoint_episode(e.path()) >= 0) checkpoints.push_back(e.path());
  }
  std::sort(checkpoints.begin(), checkpoints.end());
  if (checkpoints.empty()) throw IoError("'" + (dir / "checkpoints").string() + "' holds no checkpoint to select from");

  // keep the rows already scored on the same cells; test the rest
  std::vector<evaluation::SelectionRow> rows;
  for (const auto& r : evaluation::read_selection(dir)) {
    const bool exists = fs::exists(dir / "checkpoints" / r.checkpoint, ec);
    if (exists && r.cells == int64_t(cells.size())) rows.push_back(r);
  }
  std::vector<fs::path> todo;
  for (const auto& c : checkpoints) {
    const bool done = std::any_of(rows.begin(), rows.end(), [&](const auto& r) { return r.checkpoint == c.filename(); });
    if (!done) todo.push_back(c);
  }
  spdlog::info("select: {} checkpoints in '{}', {} to test on {} cells", checkpoints.size(), dir.string(), todo.size(),
               cells.size());
  std::optional<World> world;
  if (!todo.empty()) {
    world.emplace(make_world(cfg));
    Progress progress("select", int64_t(todo.size()), cfg.train.progress_interval_s);
    int64_t n = 0;
    for (const auto& c : todo) {
      rows.push_back(evaluation::score_checkpoint(cfg, *world->env, c, evaluation::checkpoint_episode(c), cells));
      progress.update(++n, c.filename().string());
    }
    progress.finish();
  }
  const auto best = evaluation::publish_selection(dir, rows);
  print_best(best, "");
  std::printf("wrote %s and %s\n", (dir / "selection.csv").c_str(), (dir / "best.ckpt").c_str());
  if (a.finalists <= 0) return 0;

  // the finalists: the best rows, each re-tested on the full standard test (every cell,
  // test.random_episodes random episodes), which decides instead of the cheaper score
  config::Config full = cfg;
  full.train.eval_random_episodes = cfg.test.random_episodes;
  const auto every = evaluation::evaluation_cells(scenario::test_grid(cfg.test).size(), 1.0);
  std::vector<evaluation::SelectionRow> finalists;
  std::vector<fs::path> to_test;
  const auto kept = evaluation::read_finalists(dir);
  for (size_t i : evaluation::best_rows(rows, size_t(a.finalists))) {
    const fs::path c = dir / "checkpoints" / rows[i].checkpoint;
    const auto done = std::find_if(kept.begin(), kept.end(), [&](const auto& r) {
      return r.checkpoint == rows[i].checkpoint && r.cells == int64_t(every.size());
    });
    if (done != kept.end()) {
      finalists.push_back(*done);
    } else {
      to_test.push_back(c);
    }
  }
  spdlog::info("select: {} finalists, {} to test on the full standard test ({} cells, {} random episodes each)",
               finalists.size() + to_test.size(), to_test.size(), every.size(), cfg.test.random_episodes);
  if (!to_test.empty()) {
    if (!world) world.emplace(make_world(cfg));
    Progress progress("finalists", int64_t(to_test.size()), cfg.train.progress_interval_s);
    int64_t n = 0;
    for (const auto& c : to_test) {
      finalists.push_back(
          evaluation::score_checkpoint(full, *world->env, c, evaluation::checkpoint_episode(c), every));
      progress.update(++n, c.filename().string());
    }
    progress.finish();
  }
  const auto final_best = evaluation::publish_selection(dir, finalists, "finalists.csv");
  print_best(final_best, " of the finalists");
  std::printf("wrote %s and %s\n", (dir / "finalists.csv").c_str(), (dir / "best.ckpt").c_str());
  return 0;
}

}  // namespace

void add_select(CLI::App& app, std::function<int()>& run) {
  auto a = std::make_shared<SelectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "select",
      "Best-controller selection: test every checkpoint of a run not tested yet, pick the best (fewest "
      "collisions, then lowest excess over the cooperative ideal, then the earliest); writes "
      "RUN_DIR/selection.csv and RUN_DIR/best.ckpt");
  cmd->add_option("run_dir", a->run_dir, "Training run folder")->required();
  cmd->add_option("--fraction", a->fraction,
                  "Share of the standard grid to test on (default: the run's train.eval_grid_fraction, or 1)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--finalists", a->finalists,
                  "Then re-test the K best on the full standard test (test.random_episodes per cell) and "
                  "pick among them instead; writes RUN_DIR/finalists.csv (default 0: off)")
      ->check(CLI::Range(0, 1000000));
  cmd->callback([&run, a] { run = [a] { return run_select(*a); }; });
}

}  // namespace rampmerge::app
