#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "agent/adam.hpp"
#include "agent/checkpoint.hpp"
#include "agent/gaussian_noise.hpp"
#include "agent/mlp.hpp"
#include "agent/replay_buffer.hpp"
#include "core/rng.hpp"

namespace rampmerge::agent {

// Every DDPG hyperparameter, with the SPEC 7 defaults.
struct DdpgConfig {
  std::vector<int> hidden{30, 30};  // hidden widths of actor and critic [paper]
  double actor_lr = 1e-3;           // Adam step size of the actor [paper]
  double critic_lr = 1e-3;          // Adam step size of the critic [paper]
  double gamma = 0.9;               // discount [paper]
  double tau = 1e-3;                // soft target update rate [default]
  int replay_capacity = 10000;      // transitions [paper]
  int batch_size = 32;              // transitions per update [paper]
  double sigma0 = 2.25;             // initial exploration noise, m/s^2 [default]
  double sigma_decay = 0.999995;    // sigma factor per decay_noise() call [default]
  double reward_scale = 1e-3;       // the critic trains on reward * reward_scale [default]
  double a_min = -5.0;              // action range, m/s^2 [paper]
  double a_max = 4.0;
  // The critic sees the action mapped onto [-1, 1] like the state (true), or in paper units.
  bool critic_normalized_action = true;  // [default]
  AdamConfig adam{};                     // betas and eps; lr is taken from actor_lr / critic_lr
  // The actor's loss adds lambda * mean(log cosh z) of its tanh pre-activation z. Its gradient,
  // lambda * tanh(z), stays finite where tanh saturates and the critic's gradient vanishes, so an
  // actor pinned at an action bound can come back. 0: off, the paper's actor [default].
  double actor_saturation_penalty = 0.0;

  bool operator==(const DdpgConfig&) const = default;
};

// Checks a config. Throws: ConfigError naming the field and the bad value.
void validate(const DdpgConfig& cfg);

// Losses of one update: the critic's mean squared TD error (on scaled rewards) and the actor's
// loss, -mean Q(s, mu(s)), evaluated with the just-updated critic.
struct UpdateStats {
  double critic_loss = 0.0;
  double actor_loss = 0.0;

  bool operator==(const UpdateStats&) const = default;
};

// DDPG (Lillicrap et al. 2016) for one scalar action: actor mu(s) -> [a_min, a_max] through
// tanh and an affine map, critic Q(s, a) with the action concatenated at its input, target
// networks with soft updates, Adam, a replay ring buffer and decaying Gaussian exploration.
//
// Everything is allocated in the constructor: act(), explore(), remember(), learn() and update()
// do not allocate. The agent is a value (copyable, comparable). Not thread-safe: act() uses
// internal scratch. Randomness: the constructor's seed gives three engines through derive_seed:
// "init" (weights), "replay" (minibatch sampling in learn()) and "noise" (explore()).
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

  // Stores a transition in the replay buffer. The reward is in paper units.
  void remember(std::span<const float> s, double a, double r, std::span<const float> s_next,
                bool done);
  // Samples a minibatch of batch_size from the replay buffer (uniform with replacement, with the
  // agent's "replay" engine) and updates. Returns nothing, and changes nothing, while the buffer
  // holds fewer than batch_size transitions.
  std::optional<UpdateStats> learn();
  // One DDPG update from the given batch (1 <= size <= batch_size):
  //   y = r * reward_scale + gamma * (1 - done) * Q'(s', mu'(s'))     (target networks)
  //   critic: one Adam step on mean (Q(s, a) - y)^2
  //   actor:  one Adam step on -mean Q(s, mu(s)) through the updated critic
  //   targets: theta' <- tau theta + (1 - tau) theta'.
  UpdateStats update(const Batch& batch);
  // The number of update() calls so far (including those from learn()).
  uint64_t updates() const { return updates_; }

  // Diagnostics on a batch without changing the agent (they use its scratch): the two losses
  // and their gradients in the networks' flat() layout. update() uses exactly these.
  double critic_loss(const Batch& batch);
  double actor_loss(const Batch& batch);
  void critic_gradient(const Batch& batch, Vector& grad);
  void actor_gradient(const Batch& batch, Vector& grad);

  // The parts, for tests, tools and checkpoints. Changing the networks is the caller's business.
  const Net& actor() const { return actor_; }
  const Net& critic() const { return critic_; }
  const Net& actor_target() const { return actor_target_; }
  const Net& critic_target() const { return critic_target_; }
  Net& actor() { return actor_; }
  Net& critic() { return critic_; }
  const Adam<S>& actor_optimizer() const { return actor_adam_; }
  const Adam<S>& critic_optimizer() const { return critic_adam_; }
  const ReplayBuffer& replay() const { return replay_; }
  // The engine learn() samples minibatches with (a copy of its current state).
  Rng replay_engine() const { return replay_rng_; }
  const GaussianNoise& noise() const { return noise_; }

  // Writes the full state: shape and config, the four networks, both Adam states, the replay
  // buffer with its cursor, the three engines, sigma and the counters. Loading it into an agent
  // built with the same state_dim and config continues bit-exactly.
  void save(BinaryWriter& w) const;
  // Reads what save() wrote. Throws: CheckpointError (naming the reader's source) if it is not an
  // agent section, or its shape differs from this agent's: state_dim, hidden widths, scalar type,
  // replay capacity, action range or critic action input. Other hyperparameters come from this
  // agent's config. On error the agent is unchanged.
  void load(BinaryReader& r);
  // An agent rebuilt from a section that save() wrote, with the state_dim and config stored in it
  // (for tools that load a checkpoint without the training config). Throws: CheckpointError.
  static BasicDdpgAgent restore(BinaryReader& r);

  // Bitwise equality of the full state (what save() writes).
  bool operator==(const BasicDdpgAgent& other) const;

 private:
  void load_batch(const Batch& batch);
  // Fills the workspaces from n transitions: state(j), next_state(j) -> const float*, action(j),
  // reward(j), done(j).
  template <class Source>
  void load_transitions(int n, const Source& src);
  UpdateStats update_loaded();
  double critic_pass(bool with_grad);  // on the loaded batch
  double actor_pass(bool with_grad);
  static Vector read_net_values(BinaryReader& r, const Net& net, const char* what);
  struct Header {
    uint32_t scalar_bytes = 0;
    int state_dim = 0;
    DdpgConfig cfg;
  };
  static Header read_header(BinaryReader& r);
  void load_body(BinaryReader& r);

  int state_dim_;
  DdpgConfig cfg_;
  // tanh output u -> action a = a_mid + a_half u; critic action input = in_mul * u + in_add
  double a_mid_;
  double a_half_;
  S in_mul_;
  S in_add_;

  Rng init_rng_;
  Rng replay_rng_;
  GaussianNoise noise_;

  Net actor_;
  Net critic_;
  Net actor_target_;
  Net critic_target_;
  Adam<S> actor_adam_;
  Adam<S> critic_adam_;
  ReplayBuffer replay_;
  uint64_t updates_ = 0;

  // preallocated scratch of the batched passes
  typename Net::Workspace ws_actor_;          // input s
  typename Net::Workspace ws_actor_target_;   // input s'
  typename Net::Workspace ws_critic_;         // input [s, a]
  typename Net::Workspace ws_critic_target_;  // input [s', mu'(s')]
  typename Net::Workspace ws_critic_pi_;      // input [s, mu(s)]
  Vector scaled_reward_;
  Vector discount_;  // gamma * (1 - done)
  Vector grad_actor_;
  Vector grad_critic_;
  std::vector<int> slots_;  // replay slots of learn()'s minibatch
  // scratch of the single-sample passes
  mutable Vector one_in_;
  mutable Vector one_out_;
  mutable Vector one_scratch_;
};

// The agent the training stage uses.
using DdpgAgent = BasicDdpgAgent<float>;

// True if the four networks of a and b are bitwise equal.
template <class S>
bool weights_equal(const BasicDdpgAgent<S>& a, const BasicDdpgAgent<S>& b) {
  return a.actor() == b.actor() && a.critic() == b.critic() &&
         a.actor_target() == b.actor_target() && a.critic_target() == b.critic_target();
}

extern template class BasicDdpgAgent<float>;
extern template class BasicDdpgAgent<double>;

}  // namespace rampmerge::agent
