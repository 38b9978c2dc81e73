#include "evaluation/run_selection.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <set>

#include "core/error.hpp"
#include "env/world.hpp"
#include "evaluation/workers.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::evaluation {

namespace fs = std::filesystem;

SelectionRule selection_rule(const config::Config& config) {
  return SelectionRule{config.select.max_stall_fraction};
}

RunSelection::RunSelection(const config::Config& config, fs::path run_dir,
                           std::vector<size_t> cells, int random_episodes, SelectionRule rule)
    : config_(config),
      run_dir_(std::move(run_dir)),
      cells_(std::move(cells)),
      random_episodes_(random_episodes),
      rule_(rule) {
  std::error_code ec;
  for (const auto& r : read_selection(run_dir_)) {
    if (r.cells == int64_t(cells_.size()) &&
        fs::exists(run_dir_ / "checkpoints" / r.checkpoint, ec)) {
      rows_.push_back(r);
    }
  }
}

std::vector<fs::path> RunSelection::unscored() const {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run_dir_ / "checkpoints", ec)) {
    if (checkpoint_episode(e.path()) < 0) continue;
    const std::string name = e.path().filename().string();
    if (std::none_of(rows_.begin(), rows_.end(),
                     [&](const auto& r) { return r.checkpoint == name; })) {
      out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

SelectionRow RunSelection::score(env::MergeEnv& env, const fs::path& checkpoint) {
  const std::string name = checkpoint.filename().string();
  std::erase_if(rows_, [&](const auto& r) { return r.checkpoint == name; });
  rows_.push_back(score_checkpoint(config_, env, checkpoint, checkpoint_episode(checkpoint), cells_,
                                   random_episodes_));
  const SelectionRow row = rows_.back();
  publish();
  return row;
}

SelectionRow RunSelection::publish() const { return publish_selection(run_dir_, rows_, rule_); }

int RunSelection::prune(int keep) const {
  if (keep <= 0) return 0;
  std::set<std::string> kept;
  for (size_t i : best_rows(rows_, size_t(keep), rule_)) kept.insert(rows_[i].checkpoint);
  std::vector<fs::path> periodic;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run_dir_ / "checkpoints", ec)) {
    if (checkpoint_episode(e.path()) >= 0) periodic.push_back(e.path());
  }
  std::sort(periodic.begin(), periodic.end());
  if (periodic.empty()) return 0;
  kept.insert(periodic.back().filename().string());  // the newest, whatever its score
  int removed = 0;
  for (const auto& p : periodic) {
    const std::string name = p.filename().string();
    const bool scored = std::any_of(rows_.begin(), rows_.end(),
                                    [&](const auto& r) { return r.checkpoint == name; });
    if (!scored || kept.count(name)) continue;
    removed += fs::remove(p, ec) ? 1 : 0;
  }
  return removed;
}

SelectionRow select_finalists(const config::Config& config, const fs::path& run_dir,
                              const std::vector<SelectionRow>& rows, int k,
                              const SelectionRule& rule, int jobs,
                              const std::function<void(int64_t, int64_t)>& on_tested) {
  const int64_t grid = int64_t(scenario::test_grid(config.test).size());
  const bool rows_are_full = config.train.eval_random_episodes == config.test.random_episodes;
  std::vector<SelectionRow> finalists;
  std::vector<const SelectionRow*> to_test;
  const auto kept = read_finalists(run_dir);
  for (size_t i : best_rows(rows, size_t(k), rule)) {
    const SelectionRow& r = rows[i];
    const auto done = std::find_if(kept.begin(), kept.end(), [&](const auto& f) {
      return f.checkpoint == r.checkpoint && f.cells == grid;
    });
    if (done != kept.end()) {
      finalists.push_back(*done);
    } else if (rows_are_full && r.cells == grid) {
      finalists.push_back(r);  // its score already is the full standard test
    } else {
      to_test.push_back(&r);
    }
  }
  spdlog::info(
      "finalists: {} of the best, {} to re-test on the full standard test ({} cells, {} random "
      "episodes "
      "each, {} job{})",
      finalists.size() + to_test.size(), to_test.size(), grid, config.test.random_episodes, jobs,
      jobs == 1 ? "" : "s");
  int64_t n = 0;
  for (const SelectionRow* r : to_test) {
    const fs::path ckpt = run_dir / "checkpoints" / r->checkpoint;
    WorkerTest t{run_dir / "config.toml", "checkpoint:" + ckpt.string(), std::nullopt, {}, run_dir};
    const auto shards = run_test_workers(t, jobs, {});
    ShardResults all;
    for (const auto& s : shards) {
      all.rows.insert(all.rows.end(), s.rows.begin(), s.rows.end());
      all.ideal.insert(all.ideal.end(), s.ideal.begin(), s.ideal.end());
    }
    SelectionRow row = score(all);
    row.checkpoint = r->checkpoint;
    row.episode = r->episode;
    finalists.push_back(row);
    if (on_tested) on_tested(++n, int64_t(to_test.size()));
  }
  return publish_selection(run_dir, finalists, rule, "finalists.csv");
}

SelectOutcome select_run(const SelectRequest& req,
                         const std::function<void(const SelectionRow&)>& on_scored) {
  const fs::path& dir = req.run_dir;
  std::error_code ec;
  if (!fs::exists(dir / "config.toml", ec)) {
    throw IoError("'" + dir.string() + "' is not a training run folder (no config.toml)");
  }
  const config::Config cfg = config::load_config(dir / "config.toml");
  // the run's own share of the grid; a run trained without scoring is scored on the whole grid
  double fraction = req.fraction.value_or(cfg.train.eval_grid_fraction);
  if (!(fraction > 0.0)) fraction = 1.0;
  const auto cells = evaluation_cells(scenario::test_grid(cfg.test).size(), fraction);
  if (cells.empty()) throw ConfigError((dir / "config.toml").string() + ": the test grid is empty");
  const SelectionRule rule = selection_rule(cfg);
  RunSelection sel(cfg, dir, cells, cfg.train.eval_random_episodes, rule);
  const int finalists = req.finalists.value_or(cfg.train.finalists);
  const int keep =
      cfg.train.keep_checkpoints > 0 ? std::max(cfg.train.keep_checkpoints, finalists) : 0;

  // SUMO starts only if there is something to score
  std::optional<env::World> world;
  auto score = [&](const fs::path& c) {
    if (!world) world.emplace(env::make_world(cfg));
    const SelectionRow r = sel.score(*world->env, c);
    if (on_scored) on_scored(r);
    sel.prune(keep);
  };
  std::string line;
  while (req.follow && std::getline(*req.follow, line)) {
    if (!line.empty()) score(dir / "checkpoints" / line);
  }
  const auto todo = sel.unscored();
  spdlog::info("select: {} checkpoints scored in '{}', {} to test on {} cells", sel.rows().size(),
               dir.string(), todo.size(), cells.size());
  for (const auto& c : todo) score(c);
  if (sel.rows().empty())
    throw IoError("'" + (dir / "checkpoints").string() + "' holds no checkpoint to select from");

  SelectOutcome out;
  out.best = sel.publish();
  if (finalists > 0) {
    world.reset();  // the finalists' tests run in worker processes
    out.best_finalist = select_finalists(cfg, dir, sel.rows(), finalists, rule, req.jobs);
  }
  out.removed = sel.prune(keep);
  return out;
}

}  // namespace rampmerge::evaluation
