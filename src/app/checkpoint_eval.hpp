#pragma once

#include <filesystem>
#include <vector>

#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "evaluation/selection.hpp"
#include "training/trainer.hpp"

namespace rampmerge::app {

// Scores each periodic checkpoint of a training run as it is written (train.eval_grid_fraction
// of the standard grid, in the training process's own SUMO) and keeps RUN_DIR/selection.csv and
// RUN_DIR/best.ckpt up to date: the same evaluation `rampmerge select` runs.
class CheckpointEvaluator {
 public:
  CheckpointEvaluator(const config::Config& config, env::MergeEnv& env, std::filesystem::path run_dir);

  // Scores the checkpoint just written after `trainer.episodes_done()` episodes.
  void evaluate(const training::Trainer& trainer, const std::filesystem::path& checkpoint);

  bool enabled() const { return !cells_.empty(); }

 private:
  const config::Config& config_;
  env::MergeEnv& env_;
  std::filesystem::path run_dir_;
  std::vector<size_t> cells_;
  std::vector<evaluation::SelectionRow> rows_;
};

}  // namespace rampmerge::app
