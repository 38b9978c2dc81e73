#include "agent/ddpg_agent.hpp"

#include <algorithm>
#include <cmath>
#include <new>
#include <sstream>
#include <string>

#include "core/assert.hpp"
#include "core/error.hpp"
#include "core/format.hpp"

namespace rampmerge::agent {

namespace {

constexpr std::string_view kAgentTag = "rampmerge.ddpg_agent";
// 2 adds actor_saturation_penalty (1 reads it as 0); 3 adds the algorithm and TD3's keys, the
// noise floor, TD3's second critic and engine, and the replay's step counts (1 and 2: DDPG,
// every transition one step); 4 adds n_step, which the trainer uses to build the returns the replay
// holds (1 to 3 read it as 1, the only value those files' runs could have had before 4 except a
// format-3 run with learner.n_step set, whose run config still says so); 5 adds bc_weight and the
// replay's demonstration flags (1 to 4 read them as 0 and none); 6 adds bc_filter (1 to 5 read
// it as q); 7 adds action_margin (1 to 6 read it as 0)
constexpr uint32_t kAgentFormat = 7;

[[noreturn]] void bad(const std::string& field, const std::string& why) {
  throw ConfigError("learner config: " + field + " " + why);
}

MlpShape actor_shape(int state_dim, const DdpgConfig& cfg) {
  return {state_dim, cfg.hidden, 1, OutputActivation::kTanh};
}

MlpShape critic_shape(int state_dim, const DdpgConfig& cfg) {
  // action concatenated at the input [default]
  return {state_dim + 1, cfg.hidden, 1, OutputActivation::kLinear};
}

AdamConfig with_lr(AdamConfig a, double lr) {
  a.lr = lr;
  return a;
}

}  // namespace

void validate(const DdpgConfig& cfg) {
  const auto num = [](double v) { return format::brief(v); };
  if (cfg.hidden.empty()) bad("learner.hidden", "must list at least one width");
  for (int w : cfg.hidden) {
    if (w < 1)
      bad("learner.hidden", "widths must be >= 1, got [" + format::join(cfg.hidden, ", ") + "]");
  }
  auto positive = [&](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) bad(name, "must be > 0, got " + num(v));
  };
  auto nonnegative = [&](const char* name, double v) {
    if (!(v >= 0.0) || !std::isfinite(v)) bad(name, "must be >= 0, got " + num(v));
  };
  positive("learner.actor_lr", cfg.actor_lr);
  positive("learner.critic_lr", cfg.critic_lr);
  if (!(cfg.gamma >= 0.0 && cfg.gamma <= 1.0))
    bad("learner.gamma", "must be in [0, 1], got " + num(cfg.gamma));
  if (!(cfg.tau > 0.0 && cfg.tau <= 1.0))
    bad("learner.tau", "must be in (0, 1], got " + num(cfg.tau));
  if (cfg.batch_size < 1)
    bad("learner.batch_size", "must be >= 1, got " + std::to_string(cfg.batch_size));
  if (cfg.replay_capacity < cfg.batch_size) {
    bad("learner.replay_capacity",
        "must be >= learner.batch_size, got " + std::to_string(cfg.replay_capacity));
  }
  nonnegative("learner.sigma0_mps2", cfg.sigma0_mps2);
  if (!(cfg.sigma_decay > 0.0 && cfg.sigma_decay <= 1.0)) {
    bad("learner.sigma_decay", "must be in (0, 1], got " + num(cfg.sigma_decay));
  }
  positive("learner.reward_scale", cfg.reward_scale);
  nonnegative("learner.actor_saturation_penalty", cfg.actor_saturation_penalty);
  if (!(cfg.action_margin >= 0.0 && cfg.action_margin <= 1.0))
    bad("learner.action_margin", "must be in [0, 1], got " + num(cfg.action_margin));
  nonnegative("learner.target_noise_mps2", cfg.target_noise_mps2);
  nonnegative("learner.target_noise_clip_mps2", cfg.target_noise_clip_mps2);
  if (cfg.policy_delay < 1)
    bad("learner.policy_delay", "must be >= 1, got " + std::to_string(cfg.policy_delay));
  nonnegative("learner.sigma_min_mps2", cfg.sigma_min_mps2);
  nonnegative("learner.bc_weight", cfg.bc_weight);
  if (cfg.n_step < 1 || cfg.n_step > 255)
    bad("learner.n_step", "must be in [1, 255], got " + std::to_string(cfg.n_step));
  if (!(cfg.a_min < cfg.a_max) || !std::isfinite(cfg.a_min) || !std::isfinite(cfg.a_max)) {
    bad("scene.a_min_mps2/a_max_mps2",
        "must satisfy a_min < a_max, got " + num(cfg.a_min) + ", " + num(cfg.a_max));
  }
  if (!(cfg.adam.beta1 >= 0.0 && cfg.adam.beta1 < 1.0)) bad("adam.beta1", "must be in [0, 1)");
  if (!(cfg.adam.beta2 >= 0.0 && cfg.adam.beta2 < 1.0)) bad("adam.beta2", "must be in [0, 1)");
  if (!(cfg.adam.eps > 0.0)) bad("adam.eps", "must be > 0");
}

template <class S>
BasicDdpgAgent<S>::BasicDdpgAgent(int state_dim, const DdpgConfig& cfg, uint64_t seed)
    : state_dim_(state_dim),
      cfg_((validate(cfg), cfg)),
      a_mid_(0.5 * (cfg.a_max + cfg.a_min)),
      a_half_(0.5 * (cfg.a_max - cfg.a_min)),
      gain_(static_cast<S>(1.0 + cfg.action_margin)),
      in_mul_(static_cast<S>(cfg.critic_normalized_action ? 1.0 : a_half_)),
      in_add_(static_cast<S>(cfg.critic_normalized_action ? 0.0 : a_mid_)),
      init_rng_(derive_seed(seed, "init")),
      replay_rng_(derive_seed(seed, "replay")),
      noise_(cfg.sigma0_mps2, cfg.sigma_decay, derive_seed(seed, "noise"), cfg.sigma_min_mps2),
      target_noise_rng_(derive_seed(seed, "target_noise")),
      init2_rng_(derive_seed(seed, "init2")),
      actor_(actor_shape(state_dim, cfg), init_rng_),
      critic_(critic_shape(state_dim, cfg), init_rng_),
      actor_target_(actor_),  // theta' <- theta (Lillicrap et al. 2016, Alg. 1)
      critic_target_(critic_),
      critic2_(critic_shape(state_dim, cfg), init2_rng_),
      critic2_target_(critic2_),
      actor_adam_(static_cast<int>(actor_.flat().size()), with_lr(cfg.adam, cfg.actor_lr)),
      critic_adam_(static_cast<int>(critic_.flat().size()), with_lr(cfg.adam, cfg.critic_lr)),
      critic2_adam_(static_cast<int>(critic2_.flat().size()), with_lr(cfg.adam, cfg.critic_lr)),
      replay_(cfg.replay_capacity, state_dim),
      ws_actor_(actor_.make_workspace(cfg.batch_size)),
      ws_actor_target_(actor_.make_workspace(cfg.batch_size)),
      ws_critic_(critic_.make_workspace(cfg.batch_size)),
      ws_critic_target_(critic_.make_workspace(cfg.batch_size)),
      ws_critic_pi_(critic_.make_workspace(cfg.batch_size)),
      ws_critic2_(critic_.make_workspace(cfg.algorithm == Algorithm::kTd3 ? cfg.batch_size : 1)),
      ws_critic2_target_(
          critic_.make_workspace(cfg.algorithm == Algorithm::kTd3 ? cfg.batch_size : 1)),
      scaled_reward_(Vector::Zero(cfg.batch_size)),
      discount_(Vector::Zero(cfg.batch_size)),
      target_(Vector::Zero(cfg.batch_size)),
      target_noise_(Vector::Zero(cfg.batch_size)),
      demo_(Vector::Zero(cfg.batch_size)),
      stored_u_(Vector::Zero(cfg.batch_size)),
      demo_keep_(Vector::Zero(cfg.batch_size)),
      grad_actor_(actor_.zero_like()),
      grad_critic_{critic_.zero_like(), critic_.zero_like()},
      one_in_(Vector::Zero(state_dim + 1)),
      one_out_(Vector::Zero(1)) {
  RM_ASSERT(state_dim >= 1, "DDPG: state_dim must be >= 1");
  // gamma^k of an n-step transition; k = 1 is gamma itself, as in the 1-step target
  gamma_pow_.resize(kMaxSteps + 1);
  gamma_pow_[0] = S(1);
  for (int k = 1; k <= kMaxSteps; ++k) {
    gamma_pow_[size_t(k)] =
        k == 1 ? static_cast<S>(cfg.gamma) : gamma_pow_[size_t(k - 1)] * static_cast<S>(cfg.gamma);
  }
  slots_.resize(static_cast<size_t>(cfg.batch_size));
  int widest = 1;
  for (int w : cfg.hidden) widest = std::max(widest, w);
  one_scratch_ = Vector::Zero(2 * widest);
}

template <class S>
double BasicDdpgAgent<S>::act(std::span<const float> state) const {
  RM_ASSERT(static_cast<int>(state.size()) == state_dim_, "act: state of the wrong size");
  for (int i = 0; i < state_dim_; ++i) one_in_(i) = static_cast<S>(state[i]);
  actor_.forward_one(std::span<const S>(one_in_.data(), static_cast<size_t>(state_dim_)),
                     std::span<S>(one_out_.data(), 1), one_scratch_);
  // tanh output mapped affinely onto [a_min, a_max] (widened by the margin, then clipped)
  const double a = a_mid_ + a_half_ * static_cast<double>(effective_u(one_out_(0)));
  return std::clamp(a, cfg_.a_min, cfg_.a_max);
}

template <class S>
double BasicDdpgAgent<S>::explore(std::span<const float> state) {
  // Gaussian exploration on the action, then clipped (docs/model.md §7)
  return std::clamp(act(state) + noise_.sample(), cfg_.a_min, cfg_.a_max);
}

template <class S>
double BasicDdpgAgent<S>::q_value(std::span<const float> state, double action) const {
  RM_ASSERT(static_cast<int>(state.size()) == state_dim_, "q_value: state of the wrong size");
  for (int i = 0; i < state_dim_; ++i) one_in_(i) = static_cast<S>(state[i]);
  const double u = (action - a_mid_) / a_half_;
  one_in_(state_dim_) =
      static_cast<S>(static_cast<double>(in_mul_) * u + static_cast<double>(in_add_));
  critic_.forward_one(std::span<const S>(one_in_.data(), static_cast<size_t>(state_dim_ + 1)),
                      std::span<S>(one_out_.data(), 1), one_scratch_);
  return static_cast<double>(one_out_(0));
}

template <class S>
void BasicDdpgAgent<S>::remember(std::span<const float> s, double a, double r,
                                 std::span<const float> s_next, bool done, int steps, bool demo) {
  replay_.add(s, a, r, s_next, done, steps, demo);
}

template <class S>
std::optional<UpdateStats> BasicDdpgAgent<S>::learn() {
  if (replay_.size() < cfg_.batch_size) return std::nullopt;
  // the same draws as replay_.sample(), read straight from the buffer
  replay_.sample_slots(replay_rng_, slots_);
  struct FromReplay {
    const ReplayBuffer& rb;
    const std::vector<int>& slots;
    const float* state(int j) const { return rb.state(slots[static_cast<size_t>(j)]).data(); }
    const float* next_state(int j) const {
      return rb.next_state(slots[static_cast<size_t>(j)]).data();
    }
    double action(int j) const { return rb.action(slots[static_cast<size_t>(j)]); }
    double reward(int j) const { return rb.reward(slots[static_cast<size_t>(j)]); }
    bool done(int j) const { return rb.done(slots[static_cast<size_t>(j)]); }
    int steps(int j) const { return rb.steps(slots[static_cast<size_t>(j)]); }
    bool demo(int j) const { return rb.demo(slots[static_cast<size_t>(j)]); }
  };
  load_transitions(cfg_.batch_size, FromReplay{replay_, slots_});
  return update_loaded(true);
}

template <class S>
void BasicDdpgAgent<S>::load_batch(const Batch& batch) {
  const int n = batch.size();
  RM_ASSERT(batch.state_dim == state_dim_, "update: batch of another state_dim");
  RM_ASSERT(static_cast<int>(batch.states.size()) == n * state_dim_ &&
                static_cast<int>(batch.next_states.size()) == n * state_dim_ &&
                batch.size() == static_cast<int>(batch.rewards.size()) &&
                batch.size() == static_cast<int>(batch.dones.size()) &&
                (batch.steps.empty() || batch.size() == static_cast<int>(batch.steps.size())) &&
                (batch.demos.empty() || batch.size() == static_cast<int>(batch.demos.size())),
            "update: inconsistent batch");
  struct FromBatch {
    const Batch& b;
    size_t d;
    const float* state(int j) const { return b.states.data() + static_cast<size_t>(j) * d; }
    const float* next_state(int j) const {
      return b.next_states.data() + static_cast<size_t>(j) * d;
    }
    double action(int j) const { return b.actions[static_cast<size_t>(j)]; }
    double reward(int j) const { return b.rewards[static_cast<size_t>(j)]; }
    bool done(int j) const { return b.dones[static_cast<size_t>(j)] != 0; }
    int steps(int j) const { return b.steps.empty() ? 1 : b.steps[static_cast<size_t>(j)]; }
    bool demo(int j) const { return !b.demos.empty() && b.demos[static_cast<size_t>(j)] != 0; }
  };
  load_transitions(n, FromBatch{batch, static_cast<size_t>(state_dim_)});
}

template <class S>
template <class Source>
void BasicDdpgAgent<S>::load_transitions(int n, const Source& src) {
  RM_ASSERT(n >= 1 && n <= cfg_.batch_size, "update: batch size outside [1, batch_size]");
  for (auto* ws :
       {&ws_actor_, &ws_actor_target_, &ws_critic_, &ws_critic_target_, &ws_critic_pi_}) {
    ws->set_batch(n);
  }
  if (td3()) {
    ws_critic2_.set_batch(n);
    ws_critic2_target_.set_batch(n);
  }
  // batch-major inputs: column c holds feature c of every sample
  const size_t ld = static_cast<size_t>(ws_actor_.ld());
  const size_t d = static_cast<size_t>(state_dim_);
  S* xc = ws_critic_.input_data();
  S* xct = ws_critic_target_.input_data();
  for (int j = 0; j < n; ++j) {
    const float* s = src.state(j);
    const float* sn = src.next_state(j);
    const size_t row = static_cast<size_t>(j);
    for (size_t c = 0; c < d; ++c) {
      xc[c * ld + row] = static_cast<S>(s[c]);
      xct[c * ld + row] = static_cast<S>(sn[c]);
    }
    // the stored action, as the critic sees it
    const double u = (src.action(j) - a_mid_) / a_half_;
    xc[d * ld + row] =
        static_cast<S>(static_cast<double>(in_mul_) * u + static_cast<double>(in_add_));
    stored_u_(j) = static_cast<S>(u);
    demo_(j) = src.demo(j) ? S(1) : S(0);
    scaled_reward_(j) = static_cast<S>(src.reward(j) * cfg_.reward_scale);
    const int k = src.steps(j);
    RM_ASSERT(k >= 1 && k <= kMaxSteps, "update: transition steps outside [1, 255]");
    discount_(j) = src.done(j) ? S(0) : gamma_pow_[size_t(k)];
  }
  // the state columns form one contiguous block: copy it to the other inputs that need it
  std::copy(xc, xc + d * ld, ws_actor_.input_data());
  std::copy(xc, xc + d * ld, ws_critic_pi_.input_data());
  std::copy(xct, xct + d * ld, ws_actor_target_.input_data());
  if (td3()) {
    std::copy(xc, xc + (d + 1) * ld, ws_critic2_.input_data());
    std::copy(xct, xct + d * ld, ws_critic2_target_.input_data());
  }
}

template <class S>
void BasicDdpgAgent<S>::compute_targets() {
  const int n = ws_critic_.batch();
  const int ld = ws_critic_.ld();
  const int d = state_dim_;

  // the target action mu'(s'); TD3 smooths it with clipped noise (Fujimoto et al. 2018, eq. 14)
  actor_target_.forward(ws_actor_target_);
  {
    const S* u = ws_actor_target_.output_data();
    S* col = ws_critic_target_.input_data() + static_cast<size_t>(d) * static_cast<size_t>(ld);
    S* col2 = ws_critic2_target_.input_data() + static_cast<size_t>(d) * static_cast<size_t>(ld);
    const double clip = cfg_.target_noise_clip_mps2;
    for (int j = 0; j < n; ++j) {
      S uj = effective_u(u[j]);
      if (td3()) {
        const double eps = std::clamp(static_cast<double>(target_noise_(j)), -clip, clip);
        uj = static_cast<S>(std::clamp(static_cast<double>(uj) + eps / a_half_, -1.0, 1.0));
      }
      col[j] = in_mul_ * uj + in_add_;
      if (td3()) col2[j] = col[j];
    }
  }
  critic_target_.forward(ws_critic_target_);
  const S* q_next = ws_critic_target_.output_data();
  const S* q2_next = nullptr;
  if (td3()) {
    critic2_target_.forward(ws_critic2_target_);
    q2_next = ws_critic2_target_.output_data();
  }
  // y = r * reward_scale + gamma^k (1 - done) Q'(s', a') (Lillicrap et al. 2016); TD3 takes the
  // smaller of the twin targets (clipped double Q)
  for (int j = 0; j < n; ++j) {
    const S qn = q2_next ? std::min(q_next[j], q2_next[j]) : q_next[j];
    target_(j) = scaled_reward_(j) + discount_(j) * qn;
  }
}

template <class S>
double BasicDdpgAgent<S>::critic_pass(int i, bool with_grad) {
  RM_ASSERT(i == 0 || (i == 1 && td3()), "critic_pass: the second critic is TD3's");
  Net& net = i == 0 ? critic_ : critic2_;
  auto& ws = i == 0 ? ws_critic_ : ws_critic2_;
  const int n = ws.batch();
  net.forward(ws);
  const S* q = ws.output_data();
  S* g = ws.output_grad_data();
  const S two_over_n = static_cast<S>(2.0 / n);
  double loss = 0.0;
  for (int j = 0; j < n; ++j) {
    const S err = q[j] - target_(j);
    loss += static_cast<double>(err) * static_cast<double>(err);
    g[j] = two_over_n * err;  // d mean(err^2) / dq
  }
  loss /= n;
  if (with_grad) net.backward(ws, &grad_critic_[i]);
  return loss;
}

template <class S>
double BasicDdpgAgent<S>::actor_pass(bool with_grad) {
  const int n = ws_actor_.batch();
  const int ld = ws_actor_.ld();
  const int d = state_dim_;

  // mu(s) into the critic's action column
  actor_.forward(ws_actor_);
  {
    const S* u = ws_actor_.output_data();
    S* col = ws_critic_pi_.input_data() + static_cast<size_t>(d) * static_cast<size_t>(ld);
    for (int j = 0; j < n; ++j) col[j] = in_mul_ * effective_u(u[j]) + in_add_;
  }
  critic_.forward(ws_critic_pi_);
  const S* q = ws_critic_pi_.output_data();
  double mean_q = 0.0;
  for (int j = 0; j < n; ++j) mean_q += static_cast<double>(q[j]);
  mean_q /= n;
  // lambda * mean(log cosh z), z = atanh(u); log cosh(atanh u) = -log(1 - u^2) / 2. Where float
  // tanh saturates (u exactly +-1) the reported value is capped at 1 - u^2 = 1e-12 (|z| ~ 14);
  // the gradient, lambda * u, needs no cap.
  const double lambda = cfg_.actor_saturation_penalty;
  double penalty = 0.0;
  if (lambda != 0.0) {
    const S* u = ws_actor_.output_data();
    for (int j = 0; j < n; ++j) {
      const double uj = static_cast<double>(u[j]);
      penalty += -0.5 * std::log(std::max(1.0 - uj * uj, 1e-12));
    }
    penalty *= lambda / n;
  }
  // behaviour cloning on the teacher's transitions that pass the filter: bc_weight * (1/n)
  // sum m_j (u_j - u_stored_j)^2, m_j = 1 where the reference beats Q(s, mu(s)). The reference is
  // Q(s, a_stored) under the updated critic (Q1 under TD3; Nair et al. 2018, eq. 6), or the critic
  // target y of the loaded batch (its n-step return, then bootstrapped)
  const double beta = cfg_.bc_weight;
  bool cloning = false;
  if (beta != 0.0) {
    for (int j = 0; j < n && !cloning; ++j) cloning = demo_(j) != S(0);
  }
  double bc = 0.0;
  if (cloning) {
    const S* ref = target_.data();
    if (cfg_.bc_filter == config::BcFilter::kQ) {
      // ws_critic_ still holds [s, a_stored]; q, of ws_critic_pi_, stays
      critic_.forward(ws_critic_);
      ref = ws_critic_.output_data();
    }
    const S* u = ws_actor_.output_data();
    for (int j = 0; j < n; ++j) {
      const bool keep = demo_(j) != S(0) && ref[j] > q[j];
      demo_keep_(j) = keep ? S(1) : S(0);
      if (keep) {
        const double e = static_cast<double>(effective_u(u[j])) - static_cast<double>(stored_u_(j));
        bc += e * e;
      }
    }
    bc *= beta / n;
  }
  if (!with_grad) return -mean_q + penalty + bc;

  // actor follows the critic's action gradient: dL/du = -(1/n) dQ/da * da/du (Silver et al. 2014)
  S* gq = ws_critic_pi_.output_grad_data();
  const S neg_inv_n = static_cast<S>(-1.0 / n);
  for (int j = 0; j < n; ++j) gq[j] = neg_inv_n;
  critic_.backward(ws_critic_pi_, nullptr, d, 1);
  const S* dq_din =
      ws_critic_pi_.input_grad_data() + static_cast<size_t>(d) * static_cast<size_t>(ld);
  S* gu = ws_actor_.output_grad_data();
  for (int j = 0; j < n; ++j) gu[j] = dq_din[j] * in_mul_;
  if (cloning) {
    const S* u = ws_actor_.output_data();
    const S two_beta_over_n = static_cast<S>(2.0 * beta / n);
    for (int j = 0; j < n; ++j)
      gu[j] += demo_keep_(j) * two_beta_over_n * (effective_u(u[j]) - stored_u_(j));
  }
  // through the margin's gain and clip: d u_eff / du = gain inside, 0 where clipped
  if (gain_ != S(1)) {
    const S* u = ws_actor_.output_data();
    for (int j = 0; j < n; ++j) gu[j] *= std::abs(gain_ * u[j]) < S(1) ? gain_ : S(0);
  }
  // then through tanh inside the actor's backward pass, with the penalty's lambda/n * u at z
  actor_.backward(ws_actor_, &grad_actor_, 0, 0, static_cast<S>(lambda / n));
  return -mean_q + penalty + bc;
}

template <class S>
UpdateStats BasicDdpgAgent<S>::update(const Batch& batch) {
  load_batch(batch);
  return update_loaded(true);
}

template <class S>
std::vector<double> BasicDdpgAgent<S>::targets(const Batch& batch,
                                               std::span<const double> noise_mps2) {
  load_batch(batch);
  RM_ASSERT(!td3() || static_cast<int>(noise_mps2.size()) == batch.size(),
            "targets: one noise value per sample");
  for (int j = 0; j < batch.size(); ++j)
    target_noise_(j) = td3() ? static_cast<S>(noise_mps2[size_t(j)]) : S(0);
  compute_targets();
  std::vector<double> y(static_cast<size_t>(batch.size()));
  for (int j = 0; j < batch.size(); ++j) y[size_t(j)] = static_cast<double>(target_(j));
  return y;
}

template <class S>
UpdateStats BasicDdpgAgent<S>::update_loaded(bool with_target_noise) {
  UpdateStats stats;
  auto step = [](Adam<S>& adam, Net& net, const Vector& grad) {
    adam.step(std::span<S>(net.flat().data(), static_cast<size_t>(net.flat().size())),
              std::span<const S>(grad.data(), static_cast<size_t>(grad.size())));
  };
  // the critics regress on y, then the actor steps through the updated critic (Lillicrap et al.
  // 2016, Alg. 1); TD3 steps the actor and every target only each policy_delay-th update
  const int n = ws_critic_.batch();
  for (int j = 0; j < n; ++j) {
    target_noise_(j) =
        td3() && with_target_noise
            ? static_cast<S>(cfg_.target_noise_mps2 * standard_normal(target_noise_rng_))
            : S(0);
  }
  compute_targets();
  stats.critic_loss = critic_pass(0, true);
  step(critic_adam_, critic_, grad_critic_[0]);
  if (td3()) {
    stats.critic_loss = 0.5 * (stats.critic_loss + critic_pass(1, true));
    step(critic2_adam_, critic2_, grad_critic_[1]);
  }
  stats.actor_updated = !td3() || (updates_ + 1) % static_cast<uint64_t>(cfg_.policy_delay) == 0;
  if (stats.actor_updated) {
    stats.actor_loss = actor_pass(true);
    step(actor_adam_, actor_, grad_actor_);
    // soft target updates
    soft_update(critic_target_, critic_, cfg_.tau);
    if (td3()) soft_update(critic2_target_, critic2_, cfg_.tau);
    soft_update(actor_target_, actor_, cfg_.tau);
  }
  ++updates_;
  RM_ASSERT(std::isfinite(stats.critic_loss) && std::isfinite(stats.actor_loss),
            "DDPG: non-finite loss");
  return stats;
}

template <class S>
void BasicDdpgAgent<S>::reseed_streams(uint64_t seed) {
  replay_rng_ = Rng(derive_seed(seed, "replay"));
  noise_.reseed(derive_seed(seed, "noise"));
  target_noise_rng_ = Rng(derive_seed(seed, "target_noise"));
}

template <class S>
double BasicDdpgAgent<S>::critic_loss(const Batch& batch, int critic) {
  load_batch(batch);
  target_noise_.setZero();
  compute_targets();
  return critic_pass(critic, false);
}

template <class S>
double BasicDdpgAgent<S>::actor_loss(const Batch& batch) {
  load_batch(batch);
  target_noise_.setZero();
  compute_targets();  // the return filter's reference
  return actor_pass(false);
}

template <class S>
void BasicDdpgAgent<S>::critic_gradient(const Batch& batch, Vector& grad, int critic) {
  load_batch(batch);
  target_noise_.setZero();
  compute_targets();
  critic_pass(critic, true);
  grad = grad_critic_[critic];
}

template <class S>
void BasicDdpgAgent<S>::actor_gradient(const Batch& batch, Vector& grad) {
  load_batch(batch);
  target_noise_.setZero();
  compute_targets();  // the return filter's reference
  actor_pass(true);
  grad = grad_actor_;
}

// ---------------------------------------------------------------------------------------------
// checkpoints

namespace {

template <class S>
void write_net_values(BinaryWriter& w, const Mlp<S>& net, const typename Mlp<S>::Vector& padded) {
  std::vector<S> values(static_cast<size_t>(net.num_parameters()));
  net.pack(padded, values);
  w.write_array(std::span<const S>(values));
}

}  // namespace

template <class S>
typename BasicDdpgAgent<S>::Vector BasicDdpgAgent<S>::read_net_values(BinaryReader& r,
                                                                      const Net& net,
                                                                      const char* what) {
  std::vector<S> values(static_cast<size_t>(net.num_parameters()));
  r.read_array(std::span<S>(values), what);
  for (S v : values) {
    if (!std::isfinite(v)) r.fail(std::string("non-finite value in ") + what);
  }
  Vector padded;
  net.unpack(values, padded);
  return padded;
}

template <class S>
void BasicDdpgAgent<S>::save(BinaryWriter& w) const {
  // shape and config
  w.write_string(kAgentTag);
  w.write_u32(kAgentFormat);
  w.write_u32(sizeof(S));
  w.write_i32(state_dim_);
  w.write_u32(static_cast<uint32_t>(cfg_.hidden.size()));
  for (int h : cfg_.hidden) w.write_i32(h);
  w.write_i32(cfg_.replay_capacity);
  w.write_i32(cfg_.batch_size);
  for (double v : {cfg_.actor_lr, cfg_.critic_lr, cfg_.gamma, cfg_.tau, cfg_.sigma0_mps2,
                   cfg_.sigma_decay, cfg_.reward_scale, cfg_.a_min, cfg_.a_max, cfg_.adam.beta1,
                   cfg_.adam.beta2, cfg_.adam.eps, cfg_.adam.lr}) {
    w.write_f64(v);
  }
  w.write_bool(cfg_.critic_normalized_action);
  w.write_f64(cfg_.actor_saturation_penalty);
  w.write_u32(static_cast<uint32_t>(cfg_.algorithm));
  w.write_f64(cfg_.target_noise_mps2);
  w.write_f64(cfg_.target_noise_clip_mps2);
  w.write_i32(cfg_.policy_delay);
  w.write_f64(cfg_.sigma_min_mps2);
  w.write_i32(cfg_.n_step);
  w.write_f64(cfg_.bc_weight);
  w.write_u32(static_cast<uint32_t>(cfg_.bc_filter));
  w.write_f64(cfg_.action_margin);

  // networks, then optimizers (step count and both moments); TD3's second critic after them
  write_net_values(w, actor_, actor_.flat());
  write_net_values(w, critic_, critic_.flat());
  write_net_values(w, actor_target_, actor_target_.flat());
  write_net_values(w, critic_target_, critic_target_.flat());
  if (td3()) {
    write_net_values(w, critic2_, critic2_.flat());
    write_net_values(w, critic2_target_, critic2_target_.flat());
  }
  auto write_adam = [&](const Net& net, const Adam<S>& adam) {
    w.write_u64(adam.steps());
    write_net_values(w, net, adam.first_moment());
    write_net_values(w, net, adam.second_moment());
  };
  write_adam(actor_, actor_adam_);
  write_adam(critic_, critic_adam_);
  if (td3()) write_adam(critic2_, critic2_adam_);

  // replay, engines, noise schedule, counters
  replay_.save(w);
  w.write_rng(init_rng_);
  w.write_rng(replay_rng_);
  noise_.save(w);
  if (td3()) {
    w.write_rng(target_noise_rng_);
    w.write_rng(init2_rng_);
  }
  w.write_u64(updates_);
}

template <class S>
typename BasicDdpgAgent<S>::Header BasicDdpgAgent<S>::read_header(BinaryReader& r,
                                                                  uint32_t* format_out) {
  // what the section is
  const std::string tag = r.read_string("agent tag");
  if (tag != kAgentTag) r.fail("not a DDPG agent section (tag '" + tag.substr(0, 40) + "')");
  const uint32_t format = r.read_u32("agent format");
  if (format < 1 || format > kAgentFormat) {
    r.fail("unsupported agent format " + std::to_string(format) + " (this build reads " +
           std::to_string(kAgentFormat) + ")");
  }
  // shape and config, in save()'s order
  Header h;
  h.scalar_bytes = r.read_u32("scalar size");
  h.state_dim = r.read_i32("state_dim");
  const uint32_t layers = r.read_u32("hidden layer count");
  if (layers > 1000) r.fail("bad hidden layer count " + std::to_string(layers));
  h.cfg.hidden.clear();
  for (uint32_t i = 0; i < layers; ++i) h.cfg.hidden.push_back(r.read_i32("hidden width"));
  h.cfg.replay_capacity = r.read_i32("replay capacity");
  h.cfg.batch_size = r.read_i32("batch size");
  for (double* v : {&h.cfg.actor_lr, &h.cfg.critic_lr, &h.cfg.gamma, &h.cfg.tau, &h.cfg.sigma0_mps2,
                    &h.cfg.sigma_decay, &h.cfg.reward_scale, &h.cfg.a_min, &h.cfg.a_max,
                    &h.cfg.adam.beta1, &h.cfg.adam.beta2, &h.cfg.adam.eps, &h.cfg.adam.lr}) {
    *v = r.read_f64("config value");
  }
  h.cfg.critic_normalized_action = r.read_bool("critic action input");
  h.cfg.actor_saturation_penalty = format >= 2 ? r.read_f64("actor saturation penalty") : 0.0;
  if (format >= 3) {
    const uint32_t algorithm = r.read_u32("algorithm");
    if (algorithm > 1) r.fail("unknown algorithm " + std::to_string(algorithm));
    h.cfg.algorithm = static_cast<Algorithm>(algorithm);
    h.cfg.target_noise_mps2 = r.read_f64("target noise");
    h.cfg.target_noise_clip_mps2 = r.read_f64("target noise clip");
    h.cfg.policy_delay = r.read_i32("policy delay");
    h.cfg.sigma_min_mps2 = r.read_f64("noise floor");
  }
  h.cfg.n_step = format >= 4 ? r.read_i32("n-step") : 1;
  if (h.cfg.n_step < 1 || h.cfg.n_step > 255) r.fail("bad n-step " + std::to_string(h.cfg.n_step));
  h.cfg.bc_weight = format >= 5 ? r.read_f64("behaviour-cloning weight") : 0.0;
  if (!(h.cfg.bc_weight >= 0.0) || !std::isfinite(h.cfg.bc_weight))
    r.fail("bad behaviour-cloning weight " + format::brief(h.cfg.bc_weight));
  const uint32_t filter = format >= 6 ? r.read_u32("behaviour-cloning filter") : 0;
  if (filter > 1) r.fail("unknown behaviour-cloning filter " + std::to_string(filter));
  h.cfg.bc_filter = static_cast<config::BcFilter>(filter);
  h.cfg.action_margin = format >= 7 ? r.read_f64("action margin") : 0.0;
  if (!(h.cfg.action_margin >= 0.0 && h.cfg.action_margin <= 1.0))
    r.fail("bad action margin " + format::brief(h.cfg.action_margin));
  if (format_out) *format_out = format;
  return h;
}

template <class S>
void BasicDdpgAgent<S>::load(BinaryReader& r) {
  marked_.reset();  // a mark belongs to the state before
  uint32_t format = 0;
  const Header h = read_header(r, &format);
  if (h.scalar_bytes != sizeof(S)) {
    r.fail("wrong shape: networks of " + std::to_string(h.scalar_bytes) +
           "-byte scalars in the file, " + std::to_string(sizeof(S)) + "-byte here");
  }
  if (h.state_dim != state_dim_) {
    r.fail("wrong shape: state_dim is " + std::to_string(h.state_dim) + " in the file, " +
           std::to_string(state_dim_) + " here");
  }
  if (h.cfg.hidden != cfg_.hidden) {
    r.fail("wrong shape: hidden widths " + format::join(h.cfg.hidden, ",") + " in the file, " +
           format::join(cfg_.hidden, ",") + " here");
  }
  if (h.cfg.replay_capacity != cfg_.replay_capacity) {
    r.fail("wrong shape: replay capacity is " + std::to_string(h.cfg.replay_capacity) +
           " in the file, " + std::to_string(cfg_.replay_capacity) + " here");
  }
  if (h.cfg.a_min != cfg_.a_min || h.cfg.a_max != cfg_.a_max ||
      h.cfg.critic_normalized_action != cfg_.critic_normalized_action) {
    r.fail("wrong shape: action range [" + std::to_string(h.cfg.a_min) + ", " +
           std::to_string(h.cfg.a_max) + "] (critic input " +
           (h.cfg.critic_normalized_action ? "normalized" : "paper units") + ") in the file, [" +
           std::to_string(cfg_.a_min) + ", " + std::to_string(cfg_.a_max) + "] here");
  }
  if (h.cfg.algorithm != cfg_.algorithm) {
    r.fail(std::string("wrong algorithm: ") + std::string(to_string(h.cfg.algorithm)) +
           " in the file, " + std::string(to_string(cfg_.algorithm)) + " here");
  }
  load_body(r, format);
}

template <class S>
BasicDdpgAgent<S> BasicDdpgAgent<S>::restore(BinaryReader& r) {
  BinaryReader peek = r;
  const Header h = read_header(peek);
  if (h.scalar_bytes != sizeof(S)) {
    r.fail("wrong shape: networks of " + std::to_string(h.scalar_bytes) +
           "-byte scalars in the file, " + std::to_string(sizeof(S)) + "-byte here");
  }
  if (h.state_dim < 1 || h.state_dim > 100000)
    r.fail("bad state_dim " + std::to_string(h.state_dim));
  try {
    validate(h.cfg);
  } catch (const ConfigError& e) {
    r.fail(std::string("bad stored config: ") + e.what());
  }
  for (int w : h.cfg.hidden) {
    if (w > 100000) r.fail("bad hidden width " + std::to_string(w));
  }
  if (h.cfg.replay_capacity > 100000000)
    r.fail("bad replay capacity " + std::to_string(h.cfg.replay_capacity));
  // every network's parameters are in the section (actor and critic, their targets, two Adam
  // moments each): a header that asks for more is corrupt, and is refused before networks of
  // that size are made (their int sizes would overflow first)
  auto parameters = [&](uint64_t in) {
    uint64_t n = 0;
    for (int w : h.cfg.hidden) {
      n += in * uint64_t(w) + uint64_t(w);
      in = uint64_t(w);
    }
    return n + in + 1;
  };
  const uint64_t need =
      4 * (parameters(uint64_t(h.state_dim)) + parameters(uint64_t(h.state_dim) + 1)) * sizeof(S);
  if (need > r.remaining()) {
    r.fail("bad shape: networks of state_dim " + std::to_string(h.state_dim) +
           " and hidden widths " + format::join(h.cfg.hidden, ",") + " need " +
           std::to_string(need) + " bytes, the section holds " + std::to_string(r.remaining()));
  }
  try {
    BasicDdpgAgent agent(h.state_dim, h.cfg, 0);
    agent.load(r);
    return agent;
  } catch (const std::bad_alloc&) {
    r.fail("cannot allocate the networks and the replay buffer of " +
           std::to_string(h.cfg.replay_capacity) + " transitions it describes");
  }
}

template <class S>
void BasicDdpgAgent<S>::load_body(BinaryReader& r, uint32_t format) {
  // read everything into a copy, so that a failure leaves this agent unchanged
  BasicDdpgAgent next(*this);
  next.actor_.flat() = read_net_values(r, actor_, "actor parameters");
  next.critic_.flat() = read_net_values(r, critic_, "critic parameters");
  next.actor_target_.flat() = read_net_values(r, actor_, "target actor parameters");
  next.critic_target_.flat() = read_net_values(r, critic_, "target critic parameters");
  if (td3()) {
    next.critic2_.flat() = read_net_values(r, critic2_, "second critic parameters");
    next.critic2_target_.flat() = read_net_values(r, critic2_, "second target critic parameters");
  }
  auto read_adam = [&](const Net& net, Adam<S>& adam) {
    const uint64_t steps = r.read_u64("Adam step count");
    const Vector m = read_net_values(r, net, "Adam first moment");
    const Vector v = read_net_values(r, net, "Adam second moment");
    adam.set_state(steps, m, v);
  };
  read_adam(actor_, next.actor_adam_);
  read_adam(critic_, next.critic_adam_);
  if (td3()) read_adam(critic2_, next.critic2_adam_);
  next.replay_.load(r, format >= 3, format >= 5);
  next.init_rng_ = r.read_rng("init engine");
  next.replay_rng_ = r.read_rng("replay engine");
  next.noise_.load(r);
  if (td3()) {
    next.target_noise_rng_ = r.read_rng("target noise engine");
    next.init2_rng_ = r.read_rng("second critic init engine");
  }
  next.updates_ = r.read_u64("update count");
  r.expect_end();
  *this = std::move(next);
}

template <class S>
bool BasicDdpgAgent<S>::operator==(const BasicDdpgAgent& o) const {
  const bool twin =
      !td3() || (critic2_ == o.critic2_ && critic2_target_ == o.critic2_target_ &&
                 critic2_adam_ == o.critic2_adam_ && target_noise_rng_ == o.target_noise_rng_ &&
                 init2_rng_ == o.init2_rng_);
  return state_dim_ == o.state_dim_ && cfg_ == o.cfg_ && init_rng_ == o.init_rng_ &&
         replay_rng_ == o.replay_rng_ && noise_ == o.noise_ && actor_ == o.actor_ &&
         critic_ == o.critic_ && actor_target_ == o.actor_target_ &&
         critic_target_ == o.critic_target_ && actor_adam_ == o.actor_adam_ &&
         critic_adam_ == o.critic_adam_ && replay_ == o.replay_ && updates_ == o.updates_ && twin;
}

template <class S>
void BasicDdpgAgent<S>::mark() {
  if (!marked_) {
    marked_.emplace(Marked{init_rng_, replay_rng_, target_noise_rng_, init2_rng_, noise_, actor_,
                           critic_, actor_target_, critic_target_, critic2_, critic2_target_,
                           actor_adam_, critic_adam_, critic2_adam_, updates_});
  } else {
    // member by member, so that the copies reuse their storage
    Marked& m = *marked_;
    m.init_rng = init_rng_;
    m.replay_rng = replay_rng_;
    m.target_noise_rng = target_noise_rng_;
    m.init2_rng = init2_rng_;
    m.noise = noise_;
    m.actor = actor_;
    m.critic = critic_;
    m.actor_target = actor_target_;
    m.critic_target = critic_target_;
    m.critic2 = critic2_;
    m.critic2_target = critic2_target_;
    m.actor_adam = actor_adam_;
    m.critic_adam = critic_adam_;
    m.critic2_adam = critic2_adam_;
    m.updates = updates_;
  }
  replay_.mark();
}

template <class S>
void BasicDdpgAgent<S>::rollback() {
  RM_ASSERT(marked_.has_value(), "rollback without mark");
  Marked& m = *marked_;
  init_rng_ = m.init_rng;
  replay_rng_ = m.replay_rng;
  target_noise_rng_ = m.target_noise_rng;
  init2_rng_ = m.init2_rng;
  noise_ = m.noise;
  actor_ = m.actor;
  critic_ = m.critic;
  actor_target_ = m.actor_target;
  critic_target_ = m.critic_target;
  critic2_ = m.critic2;
  critic2_target_ = m.critic2_target;
  actor_adam_ = m.actor_adam;
  critic_adam_ = m.critic_adam;
  critic2_adam_ = m.critic2_adam;
  updates_ = m.updates;
  replay_.rollback();
  marked_.reset();
}

template class BasicDdpgAgent<float>;
template class BasicDdpgAgent<double>;

}  // namespace rampmerge::agent
