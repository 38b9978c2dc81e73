#pragma once

#include <cstdint>
#include <string_view>

#include "dist/ranks.hpp"
#include "training/run_folder.hpp"
#include "training/trainer.hpp"
#include "training/training_loop.hpp"

namespace rampmerge::training {

// Parallel training over the ranks of an MPI job (docs/training.md, "Several cores or
// machines"): rank 0 is the learner, ranks 1..N-1 are collectors (Ape-X style, in synchronous
// rounds, so that a run is deterministic).
//
// In a round every collector steps its own SUMO, scenario stream and exploration noise with the
// actors the learner last sent, until it has taken `round_steps` env steps and is between
// episodes; meanwhile the learner makes the updates the previous round's transitions owe. Then
// the collectors' transitions and episodes go to the learner, which stores them in its replays
// in rank order, owing one update per transition once its replay holds a batch (one update per
// controlled vehicle-step, as in one process and the paper), and sends its actors back. The
// collectors act with networks that have seen the transitions of two rounds back.
//
// metrics.csv: round by round, rank 1's episodes of the round in order, then rank 2's, and so
// on; `episode` and `global_step` count over all collectors in that order. A checkpoint is
// written after the round in which the episode count reaches a multiple of
// train.checkpoint_every (named by the count reached) and after the last round; training ends
// after the round that reaches train.episodes, with its updates made. The checkpoint holds the
// learner's sections as a single-process run's (so test, select and replay read it as any
// other), one section per collector and the round state; a run resumes only with the same N.
// Deterministic for a given N, round_steps and seed.
// The checkpoint section that marks a parallel run (and holds its round state).
inline constexpr std::string_view kParallelSection = "parallel_training";

struct ParallelOptions {
  int round_steps =
      250;  // env steps per collector per round (at least; rounds end between episodes)
  bool resume = false;
};

// Trains `trainer` (this rank's) until the run's episodes are done. Precondition: 2 or more
// ranks. `run` is rank 0's run folder (nullptr on other ranks). hooks run on rank 0 only.
// SIGINT/SIGTERM on any rank end the run at the end of the round with a checkpoint. Throws:
// IoError, CheckpointError (resume), SumoError.
LoopEnd train_parallel(Trainer& trainer, RunFolder* run, const config::Config& config,
                       const dist::Ranks& ranks, const ParallelOptions& options,
                       const LoopHooks& hooks);

}  // namespace rampmerge::training
