#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "agent/adam.hpp"
#include "agent/checkpoint.hpp"
#include "agent/gaussian_noise.hpp"
#include "agent/mlp.hpp"
#include "agent/replay_buffer.hpp"
#include "config/config.hpp"
#include "core/rng.hpp"

namespace rampmerge::agent {

using config::Algorithm;

// Every DDPG/TD3 hyperparameter: the config file's [learner] table (config::LearnerConfig, whose
// defaults are docs/model.md §7's), and what the trainer adds for one network.
struct DdpgConfig : config::LearnerConfig {
  double a_min = -5.0;  // action range, m/s^2 [paper]
  double a_max = 4.0;
  // The critic sees the action mapped onto [-1, 1] like the state (true), or in paper units.
  bool critic_normalized_action = true;  // [default]
  AdamConfig adam{};                     // betas and eps; lr is taken from actor_lr / critic_lr

  bool operator==(const DdpgConfig&) const = default;
};

// Checks a config. Throws: ConfigError naming the field and the bad value.
void validate(const DdpgConfig& cfg);

// Losses of one update: the critic's mean squared TD error (on scaled rewards) and the actor's
// loss, -mean Q(s, mu(s)) (plus the saturation penalty and behaviour cloning), evaluated with the
// just-updated critic.
struct UpdateStats {
  double critic_loss = 0.0;   // TD3: the mean of the twin critics' losses
  double actor_loss = 0.0;    // 0 in a TD3 update that did not update the actor
  bool actor_updated = true;  // false in TD3's delayed steps

  bool operator==(const UpdateStats&) const = default;
};

// DDPG (Lillicrap et al. 2016) or TD3 (Fujimoto et al. 2018) for one scalar action: actor
// mu(s) -> [a_min, a_max] through tanh and an affine map, critic Q(s, a) (TD3: twin critics)
// with the action concatenated at its input, target networks with soft updates, Adam, a replay
// ring buffer and decaying Gaussian exploration.
//
// Everything is allocated in the constructor: act(), explore(), remember(), learn() and update()
// do not allocate. The agent is a value (copyable, comparable). Not thread-safe: act() uses
// internal scratch. Randomness: the constructor's seed gives engines through derive_seed:
// "init" (weights), "replay" (minibatch sampling in learn()), "noise" (explore()), and for TD3
// "init2" (the second critic) and "target_noise" (target-policy smoothing). DDPG draws from
// neither of the last two, so its runs are those of a build without TD3.
//
// S is the network scalar; DdpgAgent below is the one training uses (float; see README).
template <class S>
class BasicDdpgAgent {
 public:
  using Scalar = S;
  using Net = Mlp<S>;
  using Vector = typename Net::Vector;

  // A fresh agent. Precondition: state_dim >= 1. Throws: ConfigError for a bad config.
  BasicDdpgAgent(int state_dim, const DdpgConfig& cfg, uint64_t seed);

  int state_dim() const { return state_dim_; }
  const DdpgConfig& config() const { return cfg_; }

  // The deterministic action mu(state), in [a_min, a_max] (m/s^2). State: state_dim values,
  // already scaled to [-1, 1].
  double act(std::span<const float> state) const;
  // act(state) + N(0, sigma^2), clipped to [a_min, a_max]. Does not decay sigma.
  double explore(std::span<const float> state);
  // sigma <- sigma * sigma_decay; the trainer calls it once per vehicle-step.
  void decay_noise() { noise_.decay(); }
  double sigma() const { return noise_.sigma(); }
  // Q(state, action) of the online critic, in scaled reward units (for metrics).
  double q_value(std::span<const float> state, double action) const;

  // Stores a transition in the replay buffer. The reward is in paper units; for an n-step
  // transition it is the discounted sum of `steps` rewards, and s_next the state `steps` later,
  // so its target bootstraps with gamma^steps. `demo`: a teacher chose the action (bc_weight
  // clones it). Precondition: 1 <= steps <= kMaxSteps.
  void remember(std::span<const float> s, double a, double r, std::span<const float> s_next,
                bool done, int steps = 1, bool demo = false);
  static constexpr int kMaxSteps = 255;
  // Samples a minibatch of batch_size from the replay buffer (uniform with replacement, with the
  // agent's "replay" engine) and updates. Returns nothing, and changes nothing, while the buffer
  // holds fewer than batch_size transitions.
  std::optional<UpdateStats> learn();
  // One update from the given batch (1 <= size <= batch_size), k = the transition's steps:
  //   DDPG: y = r * reward_scale + gamma^k * (1 - done) * Q'(s', mu'(s'))     (target networks)
  //         critic: one Adam step on mean (Q(s, a) - y)^2
  //         actor:  one Adam step on -mean Q(s, mu(s)) through the updated critic, plus
  //                 bc_weight * mean m (u(s) - u_a)^2, u the actions in tanh units and m = 1 on a
  //                 demonstration whose Q(s, a) under the updated critic (bc_filter q), or whose
  //                 target y (bc_filter return), is above Q(s, mu(s)), else 0
  //         targets: theta' <- tau theta + (1 - tau) theta'.
  //   TD3:  y = r * reward_scale + gamma^k (1 - done) min(Q1'(s', a~), Q2'(s', a~)),
  //         a~ = clip(mu'(s') + clip(eps, -c, c), a_min, a_max), eps ~ N(0, target_noise^2)
  //         drawn from the agent's "target_noise" engine; both critics one Adam step on their
  //         own mean (Q_i(s, a) - y)^2; every policy_delay-th update also the actor (through Q1)
  //         and then every target network.
  UpdateStats update(const Batch& batch);
  // The critic targets y of a batch (scaled reward units), with the given target-policy noise
  // per sample (m/s^2, before clipping; TD3 only, ignored by DDPG). For tests: what update()
  // regresses on. Does not change the agent.
  std::vector<double> targets(const Batch& batch, std::span<const double> noise_mps2);
  // The number of update() calls so far (including those from learn()).
  uint64_t updates() const { return updates_; }

  // Re-derives the engines that explore and sample ("replay", "noise" keeping its sigma, and
  // "target_noise") from `seed` as the constructor does, networks untouched: each collector rank
  // of a parallel run explores with engines of its own around the learner's networks.
  void reseed_streams(uint64_t seed);

  // Diagnostics on a batch without changing the agent (they use its scratch): the losses and
  // their gradients in the networks' flat() layout, with no target-policy noise. update() uses
  // exactly these. `critic` picks the twin (0 or 1; 1 only under TD3).
  double critic_loss(const Batch& batch, int critic = 0);
  double actor_loss(const Batch& batch);
  void critic_gradient(const Batch& batch, Vector& grad, int critic = 0);
  void actor_gradient(const Batch& batch, Vector& grad);

  // The parts, for tests, tools and checkpoints. Changing the networks is the caller's business.
  const Net& actor() const { return actor_; }
  const Net& critic() const { return critic_; }
  const Net& actor_target() const { return actor_target_; }
  const Net& critic_target() const { return critic_target_; }
  // TD3's second critic and its target (built but unused under DDPG).
  const Net& critic2() const { return critic2_; }
  const Net& critic2_target() const { return critic2_target_; }
  Net& actor() { return actor_; }
  Net& critic() { return critic_; }
  Net& critic2() { return critic2_; }
  Net& actor_target() { return actor_target_; }
  Net& critic_target() { return critic_target_; }
  Net& critic2_target() { return critic2_target_; }
  bool td3() const { return cfg_.algorithm == Algorithm::kTd3; }
  const Adam<S>& actor_optimizer() const { return actor_adam_; }
  const Adam<S>& critic_optimizer() const { return critic_adam_; }
  const ReplayBuffer& replay() const { return replay_; }
  // The engine learn() samples minibatches with (a copy of its current state).
  Rng replay_engine() const { return replay_rng_; }
  const GaussianNoise& noise() const { return noise_; }

  // Writes the full state: shape and config, the four networks (six under TD3), the Adam
  // states, the replay buffer with its cursor, the engines, sigma and the counters. Loading it into
  // an agent built with the same state_dim and config continues bit-exactly.
  void save(BinaryWriter& w) const;
  // Reads what save() wrote. Throws: CheckpointError (naming the reader's source) if it is not an
  // agent section, or its shape differs from this agent's: state_dim, hidden widths, scalar type,
  // replay capacity, action range, critic action input or algorithm. Other hyperparameters come
  // from this agent's config. Files of formats 1 and 2 (DDPG, 1-step replay) still read. On error
  // the agent is unchanged.
  void load(BinaryReader& r);
  // An agent rebuilt from a section that save() wrote, with the state_dim and config stored in it
  // (for tools that load a checkpoint without the training config). Throws: CheckpointError.
  static BasicDdpgAgent restore(BinaryReader& r);

  // Bitwise equality of the full state (what save() writes).
  bool operator==(const BasicDdpgAgent& other) const;

  // Remembers the state that learning changes (networks, Adam states, engines, sigma, the update
  // count and, through its journal, the replay buffer), so that rollback() can return to it: the
  // trainer marks each episode's start and returns there when SUMO fails mid-episode. Costs a
  // copy of the networks; remembering after it costs a copy of each overwritten transition.
  void mark();
  // Returns to the state of the last mark() and forgets it: save() then writes what it would
  // have written at the mark. Precondition: mark() was called, and load() was not since.
  void rollback();

 private:
  void load_batch(const Batch& batch);
  // Fills the workspaces from n transitions: state(j), next_state(j) -> const float*, action(j),
  // reward(j), done(j).
  template <class Source>
  void load_transitions(int n, const Source& src);
  UpdateStats update_loaded(bool with_target_noise);
  // The targets y of the loaded batch into target_, with the target noise in target_noise_.
  void compute_targets();
  // Critic i's loss on the loaded batch against target_, and its gradient into grad_critic_[i].
  double critic_pass(int i, bool with_grad);
  double actor_pass(bool with_grad);
  static Vector read_net_values(BinaryReader& r, const Net& net, const char* what);
  struct Header {
    uint32_t scalar_bytes = 0;
    int state_dim = 0;
    DdpgConfig cfg;
  };
  static Header read_header(BinaryReader& r, uint32_t* format = nullptr);
  void load_body(BinaryReader& r, uint32_t format);

  int state_dim_;
  DdpgConfig cfg_;
  // tanh output u -> effective u_eff = clip(gain u, -1, 1) (gain = 1 + action_margin) -> action
  // a = a_mid + a_half u_eff; critic action input = in_mul * u_eff + in_add
  S effective_u(S u) const { return gain_ == S(1) ? u : std::clamp(gain_ * u, S(-1), S(1)); }
  double a_mid_;
  double a_half_;
  S gain_;
  S in_mul_;
  S in_add_;

  Rng init_rng_;
  Rng replay_rng_;
  GaussianNoise noise_;
  Rng target_noise_rng_;  // TD3's target-policy smoothing
  Rng init2_rng_;         // TD3's second critic (apart, so that DDPG's engines are untouched)

  Net actor_;
  Net critic_;
  Net actor_target_;
  Net critic_target_;
  Net critic2_;
  Net critic2_target_;
  Adam<S> actor_adam_;
  Adam<S> critic_adam_;
  Adam<S> critic2_adam_;
  ReplayBuffer replay_;
  uint64_t updates_ = 0;
  std::vector<S> gamma_pow_;  // gamma^k for k = 0 .. kMaxSteps

  // preallocated scratch of the batched passes
  typename Net::Workspace ws_actor_;           // input s
  typename Net::Workspace ws_actor_target_;    // input s'
  typename Net::Workspace ws_critic_;          // input [s, a]
  typename Net::Workspace ws_critic_target_;   // input [s', mu'(s')]
  typename Net::Workspace ws_critic_pi_;       // input [s, mu(s)]
  typename Net::Workspace ws_critic2_;         // input [s, a]          (TD3)
  typename Net::Workspace ws_critic2_target_;  // input [s', a~]        (TD3)
  Vector scaled_reward_;
  Vector discount_;      // gamma^k * (1 - done)
  Vector target_;        // y
  Vector target_noise_;  // TD3: per sample, m/s^2 before clipping
  Vector demo_;          // 1 where the sample is a demonstration
  Vector stored_u_;      // the stored action in tanh units
  Vector demo_keep_;     // 1 where behaviour cloning applies (the Q filter passes)
  Vector grad_actor_;
  Vector grad_critic_[2];
  std::vector<int> slots_;  // replay slots of learn()'s minibatch

  // what mark() remembers (the replay buffer keeps its own journal)
  struct Marked {
    Rng init_rng, replay_rng, target_noise_rng, init2_rng;
    GaussianNoise noise;
    Net actor, critic, actor_target, critic_target, critic2, critic2_target;
    Adam<S> actor_adam, critic_adam, critic2_adam;
    uint64_t updates = 0;
  };
  std::optional<Marked> marked_;
  // scratch of the single-sample passes
  mutable Vector one_in_;
  mutable Vector one_out_;
  mutable Vector one_scratch_;
};

// The agent the training stage uses.
using DdpgAgent = BasicDdpgAgent<float>;

// True if the networks of a and b (four, six under TD3) are bitwise equal.
template <class S>
bool weights_equal(const BasicDdpgAgent<S>& a, const BasicDdpgAgent<S>& b) {
  return a.actor() == b.actor() && a.critic() == b.critic() &&
         a.actor_target() == b.actor_target() && a.critic_target() == b.critic_target() &&
         (!a.td3() || (a.critic2() == b.critic2() && a.critic2_target() == b.critic2_target()));
}

extern template class BasicDdpgAgent<float>;
extern template class BasicDdpgAgent<double>;

}  // namespace rampmerge::agent
