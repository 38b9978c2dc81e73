#include "libtorch_ddpg.hpp"

#include <torch/torch.h>

#include <cmath>
#include <utility>

namespace rampmerge::bench {

namespace {

// state -> hidden... -> 1, ReLU hidden, tanh or linear output.
struct MlpImpl : torch::nn::Module {
  MlpImpl(int inputs, const std::vector<int>& hidden, bool tanh_out) : tanh_out_(tanh_out) {
    int in = inputs;
    for (size_t l = 0; l <= hidden.size(); ++l) {
      const int out = l < hidden.size() ? hidden[l] : 1;
      layers_.push_back(register_module("fc" + std::to_string(l), torch::nn::Linear(in, out)));
      in = out;
    }
  }
  torch::Tensor forward(torch::Tensor x) {
    for (size_t l = 0; l < layers_.size(); ++l) {
      x = layers_[l]->forward(x);
      if (l + 1 < layers_.size()) x = torch::relu(x);
    }
    return tanh_out_ ? torch::tanh(x) : x;
  }
  // Copies parameters in pack() order (W column by column, then b, per layer).
  void load(const std::vector<float>& p) {
    torch::NoGradGuard no_grad;
    size_t k = 0;
    for (auto& layer : layers_) {
      auto w = layer->weight.accessor<float, 2>();
      for (int64_t i = 0; i < layer->weight.size(1); ++i) {
        for (int64_t o = 0; o < layer->weight.size(0); ++o) w[o][i] = p[k++];
      }
      auto b = layer->bias.accessor<float, 1>();
      for (int64_t o = 0; o < layer->bias.size(0); ++o) b[o] = p[k++];
    }
  }
  std::vector<double> dump() const {
    std::vector<double> p;
    for (const auto& layer : layers_) {
      auto w = layer->weight.accessor<float, 2>();
      for (int64_t i = 0; i < layer->weight.size(1); ++i) {
        for (int64_t o = 0; o < layer->weight.size(0); ++o) p.push_back(w[o][i]);
      }
      auto b = layer->bias.accessor<float, 1>();
      for (int64_t o = 0; o < layer->bias.size(0); ++o) p.push_back(b[o]);
    }
    return p;
  }

  bool tanh_out_;
  std::vector<torch::nn::Linear> layers_;
};
TORCH_MODULE(Mlp);

struct Tensors {
  torch::Tensor s, a_in, r, gd, s2;  // r already scaled; gd = gamma (1 - done)
};

}  // namespace

struct TorchDdpg::Impl {
  explicit Impl(const TorchDdpgSpec& sp)
      : spec(sp),
        actor(sp.state_dim, sp.hidden, true),
        critic(sp.state_dim + 1, sp.hidden, false),
        actor_t(sp.state_dim, sp.hidden, true),
        critic_t(sp.state_dim + 1, sp.hidden, false),
        critic2(sp.state_dim + 1, sp.hidden, false),
        critic2_t(sp.state_dim + 1, sp.hidden, false),
        actor_opt(actor->parameters(),
                  torch::optim::AdamOptions(sp.actor_lr).betas({sp.beta1, sp.beta2}).eps(sp.eps)),
        critic_opt(
            critic_parameters(sp),
            torch::optim::AdamOptions(sp.critic_lr).betas({sp.beta1, sp.beta2}).eps(sp.eps)) {
    actor->load(sp.actor);
    critic->load(sp.critic);
    actor_t->load(sp.actor_target);
    critic_t->load(sp.critic_target);
    if (sp.td3) {
      critic2->load(sp.critic2);
      critic2_t->load(sp.critic2_target);
    }
    a_mid = 0.5 * (sp.a_max + sp.a_min);
    a_half = 0.5 * (sp.a_max - sp.a_min);
    in_mul = sp.critic_normalized_action ? 1.0 : a_half;
    in_add = sp.critic_normalized_action ? 0.0 : a_mid;
  }

  // Both critics' parameters under TD3 (one Adam over both is two Adams: it is per parameter).
  std::vector<torch::Tensor> critic_parameters(const TorchDdpgSpec& sp) {
    auto p = critic->parameters();
    if (sp.td3) {
      for (auto& t : critic2->parameters()) p.push_back(t);
    }
    return p;
  }

  void update(const Tensors& b) {
    // critic target y = r * scale + gamma (1 - done) Q'(s', mu'(s')); TD3: the smaller twin at a
    // smoothed target action
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      torch::Tensor u2 = actor_t->forward(b.s2);
      if (spec.td3 && spec.target_noise > 0.0) {
        const torch::Tensor eps = (torch::randn_like(u2) * spec.target_noise)
                                      .clamp(-spec.target_noise_clip, spec.target_noise_clip);
        u2 = (u2 + eps / a_half).clamp(-1.0, 1.0);
      }
      const torch::Tensor x2 = torch::cat({b.s2, u2 * in_mul + in_add}, 1);
      torch::Tensor q2 = critic_t->forward(x2);
      if (spec.td3) q2 = torch::min(q2, critic2_t->forward(x2));
      y = b.r + b.gd * q2;
    }
    const torch::Tensor x = torch::cat({b.s, b.a_in}, 1);
    torch::Tensor critic_loss = torch::mse_loss(critic->forward(x), y);
    if (spec.td3) critic_loss = critic_loss + torch::mse_loss(critic2->forward(x), y);
    critic_opt.zero_grad();
    critic_loss.backward();
    critic_opt.step();
    if (spec.td3 && ++critic_updates % spec.policy_delay != 0) return;

    // actor through the updated critic
    const torch::Tensor u = actor->forward(b.s);
    const torch::Tensor actor_loss =
        -critic->forward(torch::cat({b.s, u * in_mul + in_add}, 1)).mean();
    actor_opt.zero_grad();
    actor_loss.backward();
    actor_opt.step();

    // soft target updates: theta' <- tau theta + (1 - tau) theta'
    torch::NoGradGuard no_grad;
    std::vector<std::pair<MlpImpl*, MlpImpl*>> pairs{{actor_t.ptr().get(), actor.ptr().get()},
                                                     {critic_t.ptr().get(), critic.ptr().get()}};
    if (spec.td3) pairs.push_back({critic2_t.ptr().get(), critic2.ptr().get()});
    for (auto [target, online] : pairs) {
      auto tp = target->parameters();
      auto op = online->parameters();
      for (size_t i = 0; i < tp.size(); ++i) tp[i].mul_(1.0 - spec.tau).add_(op[i], spec.tau);
    }
  }

  TorchDdpgSpec spec;
  Mlp actor, critic, actor_t, critic_t, critic2, critic2_t;
  int64_t critic_updates = 0;
  torch::optim::Adam actor_opt, critic_opt;
  double a_mid = 0.0, a_half = 1.0, in_mul = 1.0, in_add = 0.0;
  std::vector<Tensors> batches;
};

TorchDdpg::TorchDdpg(const TorchDdpgSpec& spec) : impl_(std::make_unique<Impl>(spec)) {}
TorchDdpg::~TorchDdpg() = default;

int TorchDdpg::add_batch(const TorchBatch& batch) {
  const auto n = static_cast<int64_t>(batch.actions.size());
  const int64_t d = impl_->spec.state_dim;
  Tensors t;
  t.s = torch::from_blob(const_cast<float*>(batch.states.data()), {n, d}, torch::kFloat32).clone();
  t.s2 = torch::from_blob(const_cast<float*>(batch.next_states.data()), {n, d}, torch::kFloat32)
             .clone();
  t.a_in = torch::empty({n, 1}, torch::kFloat32);
  t.r = torch::empty({n, 1}, torch::kFloat32);
  t.gd = torch::empty({n, 1}, torch::kFloat32);
  auto a = t.a_in.accessor<float, 2>();
  auto r = t.r.accessor<float, 2>();
  auto g = t.gd.accessor<float, 2>();
  for (int64_t j = 0; j < n; ++j) {
    const double u = (batch.actions[static_cast<size_t>(j)] - impl_->a_mid) / impl_->a_half;
    a[j][0] = static_cast<float>(impl_->in_mul * u + impl_->in_add);
    r[j][0] = static_cast<float>(batch.rewards[static_cast<size_t>(j)] * impl_->spec.reward_scale);
    g[j][0] = static_cast<float>(batch.dones[static_cast<size_t>(j)] ? 0.0 : impl_->spec.gamma);
  }
  impl_->batches.push_back(std::move(t));
  return static_cast<int>(impl_->batches.size()) - 1;
}

void TorchDdpg::update(int batch_index) {
  impl_->update(impl_->batches[static_cast<size_t>(batch_index)]);
}

std::vector<double> TorchDdpg::actor_parameters() const { return impl_->actor->dump(); }
std::vector<double> TorchDdpg::critic_parameters() const { return impl_->critic->dump(); }
std::vector<double> TorchDdpg::critic2_parameters() const { return impl_->critic2->dump(); }

void TorchDdpg::set_threads(int n) { torch::set_num_threads(n); }
int TorchDdpg::threads() { return torch::get_num_threads(); }
std::string TorchDdpg::version() { return TORCH_VERSION; }

}  // namespace rampmerge::bench
