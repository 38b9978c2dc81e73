#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "agent/checkpoint.hpp"
#include "agent/ddpg_agent.hpp"
#include "agent/n_step.hpp"
#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "env/runner.hpp"
#include "ideal/oracle.hpp"
#include "observation/observation.hpp"
#include "policy/policy.hpp"

namespace rampmerge::training {

// What one training episode came to: one row of metrics.csv.
struct EpisodeRecord {
  int64_t episode = 0;      // 1-based index of the episode
  int64_t global_step = 0;  // env steps since training began, after this episode
  int steps = 0;
  reward::Outcome outcome = reward::Outcome::kRunning;
  double ego_return = 0.0;      // paper units
  double front_return = 0.0;    // full scene: the front merge vehicle's return (0 if absent)
  double traffic_return = 0.0;  // mean return per traffic vehicle, paper units
  double sigma = 0.0;           // merge network's exploration std after the episode
  double traffic_sigma = 0.0;
  double critic_loss = 0.0;  // merge network, mean over the episode's updates (0 if none)
  double actor_loss = 0.0;
  double traffic_critic_loss = 0.0;
  double traffic_actor_loss = 0.0;
  int merge_updates = 0;  // gradient updates this episode
  int traffic_updates = 0;
  int reactive_vehicles = 0;
  double ramp_length_m = 0.0;
  double differential_m = 0.0;
  double gap_m = 0.0;
  bool demo = false;  // the merge vehicles played the teacher (train.demo_fraction; not in the csv)

  bool operator==(const EpisodeRecord&) const = default;
};

// The DDPG hyperparameters of the config, for one network's action range.
agent::DdpgConfig ddpg_config(const config::LearnerConfig& learner, const Limits& limits);

// Multi-agent DDPG self-play (docs/model.md §7). The merge network drives every merge vehicle and
// learns from each of their steps; the traffic network drives every reactive traffic vehicle and
// learns from each of theirs; the two networks are separate. Constant and random traffic follow
// their rules. Every controlled vehicle-step adds one transition to its network's replay and
// makes one gradient update.
//
// With train.demo_fraction > 0, that share of the episodes (drawn per episode) are the teacher's:
// their traffic is drawn from the constant and random policies only, and the merge vehicles play
// the plans of ideal::Oracle::replan_episode (the test's causal `replan` ego) instead of their
// network plus noise. Their transitions enter the merge replay and update the merge network like
// any others (DDPG learns off-policy): demonstrations of merges the network rarely finds alone.
//
//   Trainer trainer(config, env);
//   while (!trainer.step()) {}   // one env step + updates; true when all episodes are done
//
// Episodes draw their scenario and their SUMO-side randomness from seeds derived from the config
// seed and the episode index, so a run resumed from a checkpoint taken between episodes continues
// bit-exactly.
class Trainer {
 public:
  // Fresh networks. Throws: ConfigError for bad hyperparameters.
  Trainer(const config::Config& config, env::MergeEnv& env);

  // One env step with exploration and learning; begins the next episode first if none is running.
  // Returns true once train.episodes episodes are done (then it does nothing).
  bool step();

  // True if the last step() ended an episode; last_episode() then describes it.
  bool episode_finished() const { return episode_finished_; }
  const EpisodeRecord& last_episode() const { return record_; }

  // Episodes finished so far, and the target.
  int64_t episodes_done() const { return episodes_done_; }
  int64_t episodes_total() const { return episodes_total_; }
  void set_episodes_total(int64_t n) { episodes_total_ = n; }
  int64_t global_steps() const { return global_steps_; }
  // The vehicles present after each env step of this process, summed (what SUMO's side of a
  // step costs grows with it; not saved in checkpoints).
  int64_t vehicle_steps() const { return vehicle_steps_; }
  bool in_episode() const { return in_episode_; }

  const agent::DdpgAgent& merge_agent() const { return *merge_; }
  const agent::DdpgAgent& traffic_agent() const { return *traffic_; }

  // An observer for one episode (captures), or nullptr; given the 0-based episode index and the
  // seed its env reset gets. Observers see the episode exactly as MergeEnv runs it.
  using EpisodeHook = std::function<env::StepObserver*(int64_t episode, uint64_t seed)>;
  void set_episode_hook(EpisodeHook hook) { hook_ = std::move(hook); }

  // Parallel training (training/parallel_loop.hpp) runs one Trainer per rank.
  // Rank r > 0 draws its scenarios, SUMO seeds and its agents' exploration and replay engines
  // from streams of its own (derived from the seed and "train/rank" r); rank 0 keeps those of a
  // single-process run. Call before the first step().
  void set_rank_stream(int rank);
  // A collector's trainer: each transition goes to `sink` (merge: the merge network's, else the
  // traffic network's; demo: the teacher's action) instead of its own replay, and no update is
  // made.
  using TransitionSink =
      std::function<void(bool merge, std::span<const float> s, double a, double r,
                         std::span<const float> s_next, bool done, int steps, bool demo)>;
  void set_transition_sink(TransitionSink sink) { sink_ = std::move(sink); }
  // A learner's trainer: stores a collector's transition in its network's replay. Returns true
  // if the replay then holds a batch (the single-process rule: that transition owes an update).
  bool remember(bool merge, std::span<const float> s, double a, double r,
                std::span<const float> s_next, bool done, int steps, bool demo);
  // `merge` updates of the merge network, then `traffic` of the traffic network (each a
  // minibatch from its replay). Precondition: both replays hold a batch if asked to update.
  void learn(int64_t merge, int64_t traffic);
  // Decays each network's exploration sigma as `merge` and `traffic` more of its vehicle-steps
  // would (other ranks' steps, so that sigma follows the run's steps as in one process).
  void decay_noise(int64_t merge, int64_t traffic);
  // One actor's parameters (the merge network's, else the traffic network's; flat()), to send
  // to the other ranks, and to set from a rank that learns that network.
  std::string actor_parameters(bool merge) const;
  void set_actor_parameters(bool merge, std::string_view bytes);

  // Keeps the state at the start of each episode from the next one on (both agents mark it, see
  // DdpgAgent::mark), so that abandon_episode() can return to it. Off by default: a learner fed
  // by collectors remembers between its own episodes, and would journal without end.
  void keep_episode_start() { keep_start_ = true; }
  // Drops the episode running (SUMO failed in it) and returns to the state after the last complete
  // one, as save() would have written it then. Precondition: keep_episode_start() was called
  // before that episode began.
  void abandon_episode();

  // Adds the trainer's and both agents' sections. Precondition: !in_episode().
  void save(agent::CheckpointFile& file) const;
  // Restores what save() wrote. Throws: CheckpointError if the checkpoint belongs to another
  // scene, config or network shape (naming the file and what differs).
  void load(const agent::CheckpointFile& file);

  // A key of the config that must match on resume: everything but the episode count.
  static std::string resume_key(const config::Config& config);

 private:
  struct Pending {
    int slot;
    agent::DdpgAgent* agent;
    observation::Observation obs;
    double action;
  };

  void begin_episode();
  void end_episode();

  const config::Config& config_;
  env::MergeEnv& env_;
  std::unique_ptr<agent::DdpgAgent> merge_;
  std::unique_ptr<agent::DdpgAgent> traffic_;
  std::unique_ptr<policy::Policy> constant_;
  std::unique_ptr<policy::Policy> random_;

  EpisodeHook hook_;
  env::StepObserver* observer_ = nullptr;  // of the current episode

  uint64_t stream_seed_;  // the seed episodes derive theirs from (set_rank_stream)
  TransitionSink sink_;
  int64_t episodes_total_;
  int64_t episodes_done_ = 0;
  int64_t global_steps_ = 0;
  int64_t vehicle_steps_ = 0;
  bool in_episode_ = false;
  bool episode_finished_ = false;
  bool keep_start_ = false;  // keep_episode_start()
  bool marked_ = false;      // the agents hold the running episode's start
  int64_t start_global_steps_ = 0;
  EpisodeRecord record_;
  // train.demo_fraction: the replanning teacher (none at 0), and the running episode's plans when
  // it is the teacher's (by merge vehicle role)
  config::Config demo_world_;  // the config of the teacher's world and its episodes' draws
  std::unique_ptr<ideal::Oracle> teacher_;
  bool demo_ = false;
  ideal::Plan demo_ego_;
  std::optional<ideal::Plan> demo_front_;
  double merge_critic_sum_ = 0, merge_actor_sum_ = 0, traffic_critic_sum_ = 0,
         traffic_actor_sum_ = 0;
  double traffic_return_sum_ = 0;
  int merge_actor_updates_ = 0, traffic_actor_updates_ = 0;  // TD3 delays some

  // per-step buffers, kept to avoid allocation
  std::vector<double> accel_;
  std::vector<Pending> pending_;
  std::vector<observation::Observation> obs_;  // by slot, for the current snapshot
  std::vector<uint8_t> has_obs_;
  std::vector<agent::NStepReturns> returns_;  // by slot: the vehicle's pending n-step window
};

}  // namespace rampmerge::training
