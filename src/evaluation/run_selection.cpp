#include "evaluation/run_selection.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <set>

#include "core/error.hpp"
#include "evaluation/workers.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::evaluation {

namespace fs = std::filesystem;

SelectionRule selection_rule(const config::Config& config) {
  return SelectionRule{config.select.max_stall_fraction};
}

RunSelection::RunSelection(const config::Config& config, fs::path run_dir, std::vector<size_t> cells,
                           int random_episodes, SelectionRule rule)
    : config_(config),
      run_dir_(std::move(run_dir)),
      cells_(std::move(cells)),
      random_episodes_(random_episodes),
      rule_(rule) {
  std::error_code ec;
  for (const auto& r : read_selection(run_dir_)) {
    if (r.cells == int64_t(cells_.size()) && fs::exists(run_dir_ / "checkpoints" / r.checkpoint, ec)) {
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
    if (std::none_of(rows_.begin(), rows_.end(), [&](const auto& r) { return r.checkpoint == name; })) {
      out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

SelectionRow RunSelection::score(env::MergeEnv& env, const fs::path& checkpoint) {
  const std::string name = checkpoint.filename().string();
  std::erase_if(rows_, [&](const auto& r) { return r.checkpoint == name; });
  rows_.push_back(
      score_checkpoint(config_, env, checkpoint, checkpoint_episode(checkpoint), cells_, random_episodes_));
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
    const bool scored = std::any_of(rows_.begin(), rows_.end(), [&](const auto& r) { return r.checkpoint == name; });
    if (!scored || kept.count(name)) continue;
    removed += fs::remove(p, ec) ? 1 : 0;
  }
  return removed;
}

SelectionRow select_finalists(const config::Config& config, const fs::path& run_dir,
                              const std::vector<SelectionRow>& rows, int k, const SelectionRule& rule, int jobs,
                              const std::function<void(int64_t, int64_t)>& on_tested) {
  const int64_t grid = int64_t(scenario::test_grid(config.test).size());
  const bool rows_are_full = config.train.eval_random_episodes == config.test.random_episodes;
  std::vector<SelectionRow> finalists;
  std::vector<const SelectionRow*> to_test;
  const auto kept = read_finalists(run_dir);
  for (size_t i : best_rows(rows, size_t(k), rule)) {
    const SelectionRow& r = rows[i];
    const auto done = std::find_if(kept.begin(), kept.end(),
                                   [&](const auto& f) { return f.checkpoint == r.checkpoint && f.cells == grid; });
    if (done != kept.end()) {
      finalists.push_back(*done);
    } else if (rows_are_full && r.cells == grid) {
      finalists.push_back(r);  // its score already is the full standard test
    } else {
      to_test.push_back(&r);
    }
  }
  spdlog::info("finalists: {} of the best, {} to re-test on the full standard test ({} cells, {} random episodes "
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

}  // namespace rampmerge::evaluation
