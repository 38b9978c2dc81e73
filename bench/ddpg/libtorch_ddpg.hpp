#pragma once

// The libtorch baseline: the same DDPG or TD3 update written the usual PyTorch way (nn::Linear
// modules, autograd, torch::optim::Adam, soft updates with mul_/add_). This header is plain C++ so
// that only libtorch_ddpg.cpp includes torch/torch.h (that one file takes ~30 s to compile).

#include <memory>
#include <string>
#include <vector>

namespace rampmerge::bench {

// Everything the update needs, in plain types.
struct TorchDdpgSpec {
  int state_dim = 6;
  std::vector<int> hidden{30, 30};
  double actor_lr = 1e-3, critic_lr = 1e-3, gamma = 0.9, tau = 1e-3, reward_scale = 1e-3;
  double a_min = -5.0, a_max = 4.0;
  bool critic_normalized_action = true;
  double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  // Initial parameters in agent::Mlp::pack() order (per layer: W column by column, then b).
  std::vector<float> actor, critic, actor_target, critic_target;
  // TD3 (Fujimoto et al. 2018): twin critics, clipped double-Q target, target-policy smoothing
  // (std and clip in m/s^2; std 0 draws nothing), actor and targets every policy_delay updates.
  bool td3 = false;
  std::vector<float> critic2, critic2_target;
  double target_noise = 0.9, target_noise_clip = 2.25;
  int policy_delay = 2;
};

// One minibatch, sample-major, paper units (as agent::Batch).
struct TorchBatch {
  std::vector<float> states, next_states;
  std::vector<double> actions, rewards;
  std::vector<unsigned char> dones;
};

class TorchDdpg {
 public:
  explicit TorchDdpg(const TorchDdpgSpec& spec);
  ~TorchDdpg();
  TorchDdpg(const TorchDdpg&) = delete;
  TorchDdpg& operator=(const TorchDdpg&) = delete;

  // Converts a batch to tensors once, outside the timed loop; returns its index.
  int add_batch(const TorchBatch& batch);
  // One DDPG (or TD3) update from a stored batch.
  void update(int batch_index);
  // The actor's and critic's parameters in pack() order.
  std::vector<double> actor_parameters() const;
  std::vector<double> critic_parameters() const;
  std::vector<double> critic2_parameters() const;

  // Intra-op threads of libtorch (process-wide).
  static void set_threads(int n);
  static int threads();
  static std::string version();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rampmerge::bench
