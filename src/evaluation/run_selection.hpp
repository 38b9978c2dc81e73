#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <istream>
#include <optional>
#include <vector>

#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "evaluation/selection.hpp"

namespace rampmerge::evaluation {

// The best-controller selection of one training run folder (docs/model.md §7): every periodic
// checkpoint in RUN_DIR/checkpoints scored on the same cells of the standard grid, kept in
// RUN_DIR/selection.csv, with RUN_DIR/best.ckpt the best of them by `rule`.
//
//   RunSelection sel(config, run_dir, cells, random_episodes, rule);
//   for (const auto& c : sel.unscored()) sel.score(env, c);
//   sel.publish();
class RunSelection {
 public:
  // Reads the rows of selection.csv that were scored on as many cells (and whose checkpoint is
  // still there). Throws: IoError if selection.csv is malformed.
  RunSelection(const config::Config& config, std::filesystem::path run_dir,
               std::vector<size_t> cells, int random_episodes, SelectionRule rule);

  // The periodic checkpoints of the run that have no row yet, oldest first.
  std::vector<std::filesystem::path> unscored() const;

  // Scores one checkpoint in `env` (replacing any row it had) and publishes. Returns its row.
  // Throws: CheckpointError, SumoError, IoError.
  SelectionRow score(env::MergeEnv& env, const std::filesystem::path& checkpoint);

  // Writes selection.csv and best.ckpt; returns the best row. Precondition: !rows().empty().
  SelectionRow publish() const;

  // Deletes the periodic checkpoints that are neither among the `keep` best rows nor the newest
  // checkpoint (nor unscored). Returns how many it deleted. keep = 0 deletes nothing.
  int prune(int keep) const;

  const std::vector<SelectionRow>& rows() const { return rows_; }
  const std::vector<size_t>& cells() const { return cells_; }
  int random_episodes() const { return random_episodes_; }

 private:
  const config::Config& config_;
  std::filesystem::path run_dir_;
  std::vector<size_t> cells_;
  int random_episodes_;
  SelectionRule rule_;
  std::vector<SelectionRow> rows_;
};

// The selection rule of a config (select.max_stall_fraction).
SelectionRule selection_rule(const config::Config& config);

// The finalists (docs/model.md §7): the k best rows by `rule`, each re-tested on the full standard
// test (every cell, test.random_episodes random episodes) in `jobs` worker processes unless its
// row already is one (scored on every cell with as many random episodes). Keeps
// RUN_DIR/finalists.csv (rows tested before are not tested again) and copies the best finalist to
// RUN_DIR/best.ckpt. `on_tested` is called after each re-test with the count so far. Returns the
// best finalist. Starts no SUMO in this process. Throws: Error, IoError, CheckpointError.
// Precondition: !rows.empty(), k >= 1.
SelectionRow select_finalists(
    const config::Config& config, const std::filesystem::path& run_dir,
    const std::vector<SelectionRow>& rows, int k, const SelectionRule& rule, int jobs,
    const std::function<void(int64_t done, int64_t total)>& on_tested = {});

// What `rampmerge select` is asked to do for a run folder.
struct SelectRequest {
  std::filesystem::path run_dir;
  std::optional<double>
      fraction;  // share of the grid (default: the run's train.eval_grid_fraction, or 1)
  std::optional<int> finalists;  // default: the run's train.finalists
  int jobs = 1;                  // worker processes for the finalists' tests
  std::istream* follow =
      nullptr;  // the training run's scorer: checkpoint names, one a line, until EOF
};

// How a selection came out.
struct SelectOutcome {
  SelectionRow best;                          // of selection.csv
  std::optional<SelectionRow> best_finalist;  // of finalists.csv, which then decides best.ckpt
  int removed = 0;                            // checkpoints pruned (train.keep_checkpoints)
};

// Scores every checkpoint of the run not scored yet on the same cells (those named on `follow`
// first, as they come), publishes selection.csv and best.ckpt, then runs the finalists and keeps
// only the train.keep_checkpoints best (never fewer than the finalists). `on_scored` sees each
// new row. Throws: IoError (not a run folder, no checkpoint), ConfigError, CheckpointError,
// SumoError.
SelectOutcome select_run(const SelectRequest& request,
                         const std::function<void(const SelectionRow&)>& on_scored = {});

}  // namespace rampmerge::evaluation
