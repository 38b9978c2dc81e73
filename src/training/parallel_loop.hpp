#pragma once

#include <cstdint>

#include "dist/ranks.hpp"
#include "training/run_folder.hpp"
#include "training/trainer.hpp"
#include "training/training_loop.hpp"

namespace rampmerge::training {

// Synchronous data-parallel training over the ranks of an MPI job (docs/training.md, "Several
// cores or machines"), after OpenAI baselines' MPI DDPG: every rank runs its own SUMO, scenario
// stream, exploration and replay around the same two networks.
//
// Training goes in rounds. In a round every rank steps its environment with the networks as they
// stood at the round's start, storing its transitions, until it has taken `round_steps` env
// steps and is between episodes. Then the updates of the round: the controlled vehicle-steps of
// all ranks (per network, plus the remainder carried from earlier rounds) divided by the number
// of ranks N. Each such update has every rank compute the gradient of its own minibatch; the N
// gradients are averaged in rank order (dist::Ranks::mean_in_rank_order, the same bits on every
// rank) and every rank takes the same Adam step, so the networks stay identical. One update per
// N vehicle-steps, each on N minibatches: as many sampled transitions per vehicle-step as the
// paper's one update per vehicle-step. No updates are made until every rank's replay holds a
// batch.
//
// metrics.csv: round by round, rank 0's episodes of the round in order, then rank 1's, and so
// on; `episode` and `global_step` count over all ranks in that order. A checkpoint is written
// after the round in which the episode count reaches a multiple of train.checkpoint_every (named
// by the count reached) and after the last round; training ends after the round that reaches
// train.episodes. The checkpoint holds rank 0's sections as a single-process run's (so test,
// select and replay read it as any other) and one section per other rank, and a run resumes
// only with the same N. Deterministic for a given N, round_steps and seed.
struct ParallelOptions {
  int round_steps = 250;  // env steps per rank per round (at least; rounds end between episodes)
  bool resume = false;
};

// Trains `trainer` (this rank's) until the run's episodes are done. `run` is rank 0's run folder
// (nullptr on other ranks). hooks run on rank 0 only. SIGINT/SIGTERM on any rank end the run at
// the end of the round with a checkpoint. Throws: IoError, CheckpointError (resume), SumoError.
LoopEnd train_parallel(Trainer& trainer, RunFolder* run, const config::Config& config,
                       const dist::Ranks& ranks, const ParallelOptions& options,
                       const LoopHooks& hooks);

}  // namespace rampmerge::training
