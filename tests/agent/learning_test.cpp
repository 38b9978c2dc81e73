// DDPG learns a small continuous-control task written for this test: a 1-D point mass with
// bounded acceleration must come to rest at a line (the origin) and stay there. This tests the
// learner, not traffic: a fixed seed, a bounded number of updates, a stated threshold.
//
// With this config the criterion was met within 18,000 updates for each of 10 seeds tried while
// writing the test; the budget here is 60,000 (about a second).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "agent/ddpg_agent.hpp"
#include "agent_test_util.hpp"

namespace rampmerge::agent {
namespace {

// The point mass: v' = v + a dt, x' = x + v' dt, a in [-1, 1] m/s^2, dt = 0.2 s, on a track
// |x| <= 2.5 m. Reward per step -(x^2 + 0.3 v^2 + 0.1 a^2); leaving the track ends the episode
// with -100 more. The state is (x / 2.5, v / 2), clipped to [-1, 1].
struct PointMass {
  static constexpr double kDt = 0.2;
  double x = 0.0;
  double v = 0.0;

  std::vector<float> state() const {
    return {static_cast<float>(std::clamp(x / 2.5, -1.0, 1.0)),
            static_cast<float>(std::clamp(v / 2.0, -1.0, 1.0))};
  }
  bool off_track() const { return std::abs(x) > 2.5; }
  double step(double a) {
    a = std::clamp(a, -1.0, 1.0);
    double r = -(x * x + 0.3 * v * v + 0.1 * a * a);
    v += a * kDt;
    x += v * kDt;
    if (off_track()) r -= 100.0;
    return r;
  }
};

constexpr int kSteps = 60;          // 12 s per episode
constexpr int kMaxEpisodes = 1000;  // at most 60,000 updates
constexpr double kThreshold = 0.1;  // m and m/s

// How far from rest the greedy policy stays over the last 2 s of 12, averaged over fixed starts
// before the line (some moving towards it, one away from it).
struct Evaluation {
  double x_m = 0.0;    // mean over starts of max |x| in the last 10 steps
  double v_mps = 0.0;  // the same for |v|
  double ret = 0.0;    // mean return
};

template <class Policy>
Evaluation evaluate(Policy&& policy) {
  const double starts[][2] = {{-2.0, 0.0}, {-1.5, 0.5}, {-1.0, 1.0},
                              {-0.5, 0.0}, {-2.0, 1.0}, {-1.0, -0.5}};
  Evaluation e;
  for (const auto& st : starts) {
    PointMass pm{st[0], st[1]};
    double ret = 0.0, x_max = 0.0, v_max = 0.0;
    for (int t = 0; t < kSteps; ++t) {
      ret += pm.step(policy(pm.state()));
      if (t >= kSteps - 10) {
        x_max = std::max(x_max, std::abs(pm.x));
        v_max = std::max(v_max, std::abs(pm.v));
      }
    }
    e.x_m += x_max / 6.0;
    e.v_mps += v_max / 6.0;
    e.ret += ret / 6.0;
  }
  return e;
}

// Trains until the greedy policy holds the mass at rest, or the budget runs out.
void learn_to_stop(Algorithm algorithm) {
  // the paper's DDPG (docs/model.md §7: 30-30 nets, Adam 1e-3, batch 32, replay 10,000) except:
  DdpgConfig cfg = testing::paper_config();
  cfg.a_min = -1.0;  // the task's action range
  cfg.a_max = 1.0;
  cfg.reward_scale = 1.0;  // rewards of order 1 already
  cfg.gamma = 0.95;        // a 4 s horizon: braking from 1 m/s takes 1 s
  cfg.tau = 0.005;         // targets follow faster than 1e-3 in this short run
  cfg.sigma0_mps2 = 0.5;
  cfg.sigma_decay = 0.9999;
  cfg.algorithm = algorithm;
  cfg.target_noise_mps2 = 0.2;
  cfg.target_noise_clip_mps2 = 0.5;
  DdpgAgent agent(2, cfg, 2024);

  const Evaluation untrained = evaluate([&](const std::vector<float>& s) { return agent.act(s); });
  ASSERT_FALSE(untrained.x_m < kThreshold && untrained.v_mps < kThreshold) << "the task is trivial";

  Rng env(derive_seed(2024, "env"));
  Evaluation trained;
  int episodes = 0;
  bool reached = false;
  while (!reached && episodes < kMaxEpisodes) {
    PointMass pm{uniform(env, -2.0, -0.5), uniform(env, -0.5, 1.0)};
    for (int t = 0; t < kSteps; ++t) {
      const std::vector<float> s = pm.state();
      const double a = agent.explore(s);
      const double r = pm.step(a);
      // leaving the track is terminal; the time limit is not
      agent.remember(s, a, r, pm.state(), pm.off_track());
      agent.learn();
      agent.decay_noise();
      if (pm.off_track()) break;
    }
    ++episodes;
    if (episodes % 25 == 0) {
      trained = evaluate([&](const std::vector<float>& s) { return agent.act(s); });
      reached = trained.x_m < kThreshold && trained.v_mps < kThreshold;
    }
  }
  std::printf(
      "[ info ] %s: after %d episodes, %llu updates: within %.3f m and %.3f m/s of rest, return "
      "%.1f "
      "(untrained: %.3f m, %.3f m/s, return %.1f)\n",
      std::string(to_string(algorithm)).c_str(), episodes,
      static_cast<unsigned long long>(agent.updates()), trained.x_m, trained.v_mps, trained.ret,
      untrained.x_m, untrained.v_mps, untrained.ret);
  EXPECT_TRUE(reached) << "not at rest within " << kThreshold << " m and m/s after "
                       << agent.updates() << " updates";
  EXPECT_LE(agent.updates(), 60000u);
  EXPECT_GT(trained.ret, untrained.ret);
}

TEST(DdpgLearning, StopsAPointMassAtTheLine) { learn_to_stop(Algorithm::kDdpg); }

// TD3 with its defaults for the action range of [-1, 1] (Fujimoto et al.: smoothing 0.2, clip 0.5).
TEST(Td3Learning, StopsAPointMassAtTheLine) { learn_to_stop(Algorithm::kTd3); }

}  // namespace
}  // namespace rampmerge::agent
