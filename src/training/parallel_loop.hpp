#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dist/ranks.hpp"
#include "training/run_folder.hpp"
#include "training/trainer.hpp"
#include "training/training_loop.hpp"

namespace rampmerge::training {

// Parallel training over the ranks of an MPI job (docs/training.md, "Several cores or
// machines"), in synchronous rounds so that a run is deterministic. Each network has one learner
// rank: rank 0 learns the merge network, rank 1 the traffic network. Every rank steps its own
// SUMO, scenario stream and exploration noise; its transitions go to the learner of their network.
//
// A round, on every rank: first the updates the previous round's transitions owe to the network
// this rank learns (one per transition once its replay holds a batch: one update per controlled
// vehicle-step, as in one process and the paper); then env steps, at least this rank's share of
// N * round_steps and until it is between episodes. The shares (round_shares) give the most steps
// to the ranks with the fewest updates to make, so that the ranks finish together (a step
// counted as a third of an update per vehicle present in the last round's steps); a learner
// with many updates owed may get none (with one learned network and 2 ranks this is the Ape-X
// split: rank 0 learns, rank 1 collects). Then every rank sends every other its episodes, its
// transitions and the actor it learns: each learner stores the round's transitions of its network
// in rank order, and each rank takes the other learner's actor. A rank acts with its own
// network as just updated and with the other learner's as of one round earlier. Each rank's
// exploration sigma also decays for the other ranks' vehicle-steps, so that it follows the run's
// steps as in one process.
//
// metrics.csv: round by round, rank 0's episodes of the round in order, then rank 1's, and so
// on; `episode` and `global_step` count over all ranks in that order. A checkpoint is written
// after the round in which the episode count reaches a multiple of train.checkpoint_every (named
// by the count reached) and after the last round; training ends after the round that reaches
// train.episodes, with its updates made. The checkpoint's own sections are a single-process
// run's, each network's from its learner (so test, select and replay read it as any other); beside
// them one section per rank holds that rank's other sections, and one the round state. A run
// resumes only with the same N. Deterministic for a given N, round_steps and seed.
// The checkpoint section that marks a parallel run (and holds its round state).
inline constexpr std::string_view kParallelSection = "parallel_training";

struct ParallelOptions {
  int round_steps = 250;  // env steps per rank per round, on average (round_shares)
  bool resume = false;
};

// What one env step costs, in updates: num / den.
struct StepCost {
  int64_t num = 1;
  int64_t den = 1;
};

// The env steps each rank takes in a round: `total` split so that the ranks finish together,
// where rank r first makes owed[r] updates and each env step costs `cost` updates (the loop
// takes a third of an update per vehicle in the scene: about 1 on the three-vehicle scene, 3.9
// on the full scene; docs/training.md). Water-filling: each rank gets about
// max(0, (L - owed[r]) / cost) for the level L at which the shares sum to `total`, ties broken
// towards lower ranks. Deterministic integers. Precondition: total >= 0, owed[r] >= 0, owed not
// empty, cost.num and cost.den > 0 (and owed * den, total * num well inside int64).
std::vector<int64_t> round_shares(int64_t total, const std::vector<int64_t>& owed,
                                  StepCost cost = {});

// A parallel checkpoint from every rank's own (Trainer::save, in rank order): each section of a
// single-process checkpoint from the rank that owns it (the traffic agent's from its learner, rank
// 1; every other from rank 0), then section "rank<r>" per rank holding that rank's other sections.
// The round state is the caller's to add. Precondition: 2 or more ranks.
agent::CheckpointFile compose_checkpoint(const std::vector<agent::CheckpointFile>& ranks);
// Rank r's own checkpoint (serialized) back from one compose_checkpoint made. Throws:
// CheckpointError naming the file if its rank section is missing or damaged.
std::string rank_checkpoint(const agent::CheckpointFile& file, int r);

// A collector's transition appended to `out` as bytes: merge and demo flags (bits 0 and 1), done,
// steps, state size, action, return, state, next state.
void write_transition(std::string& out, bool merge, std::span<const float> s, double a, double r,
                      std::span<const float> s1, bool done, int steps, bool demo);
// Stores the transitions that rank `rank` wrote into `bytes`, of the networks this rank learns, in
// the learner's replays in order (Trainer::remember); counts the updates they owe. Throws: Error
// naming the rank if the bytes are cut short.
void insert_transitions(Trainer& learner, const std::string& bytes, int rank, bool learns_merge,
                        bool learns_traffic, int64_t& merge_owed, int64_t& traffic_owed);

// Trains `trainer` (this rank's) until the run's episodes are done. Precondition: 2 or more
// ranks. `run` is rank 0's run folder (nullptr on other ranks). hooks run on rank 0 only.
// SIGINT/SIGTERM on any rank end the run at the end of the round with a checkpoint. Throws:
// IoError, CheckpointError (resume), SumoError.
LoopEnd train_parallel(Trainer& trainer, RunFolder* run, const config::Config& config,
                       const dist::Ranks& ranks, const ParallelOptions& options,
                       const LoopHooks& hooks);

}  // namespace rampmerge::training
