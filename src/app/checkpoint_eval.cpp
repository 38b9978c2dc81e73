#include "app/checkpoint_eval.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "scenario/scenario.hpp"

namespace rampmerge::app {

CheckpointEvaluator::CheckpointEvaluator(const config::Config& config, env::MergeEnv& env,
                                         std::filesystem::path run_dir)
    : config_(config), env_(env), run_dir_(std::move(run_dir)) {
  cells_ = evaluation::evaluation_cells(scenario::test_grid(config.test).size(), config.train.eval_grid_fraction);
  // on resume, the rows of checkpoints already scored (a kill may have left later ones unscored)
  for (const auto& r : evaluation::read_selection(run_dir_)) {
    if (r.cells == int64_t(cells_.size())) rows_.push_back(r);
  }
}

void CheckpointEvaluator::evaluate(const training::Trainer& trainer, const std::filesystem::path& checkpoint) {
  if (!enabled()) return;
  const int64_t episode = trainer.episodes_done();
  std::erase_if(rows_, [&](const auto& r) { return r.checkpoint == checkpoint.filename().string(); });
  rows_.push_back(evaluation::score_checkpoint(config_, env_, checkpoint, episode, cells_));
  const auto& r = rows_.back();
  const auto best = evaluation::publish_selection(run_dir_, rows_);
  spdlog::info("checkpoint {}: {} collisions, {} stalls in {} episodes on {} cells (excess {}); best so far {}",
               episode, r.collisions, r.stalls, r.episodes, r.cells, r.excess, best.checkpoint);
}

}  // namespace rampmerge::app
