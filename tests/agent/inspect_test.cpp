#include "agent/inspect.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "agent_test_util.hpp"

namespace rampmerge::agent {
namespace {

using testing::paper_config;
using testing::randomize;

constexpr int kDim = 3;

DdpgConfig small_config() {
  DdpgConfig cfg = paper_config();
  cfg.batch_size = 4;  // the return filter's batches: 10 demonstrations are 4 + 4 + 2
  cfg.replay_capacity = 100;
  return cfg;
}

DdpgAgent agent_of(config::Algorithm algorithm, uint64_t seed) {
  DdpgConfig cfg = small_config();
  cfg.algorithm = algorithm;
  return DdpgAgent(kDim, cfg, seed);
}

std::vector<float> state_of(int k) {
  return {static_cast<float>(std::sin(k)), static_cast<float>(std::cos(3.0 * k)),
          static_cast<float>(0.1 * (k % 7) - 0.3)};
}

// u of an action, tanh units
double to_u(const DdpgConfig& cfg, double a) {
  return (a - (cfg.a_max + cfg.a_min) / 2) / ((cfg.a_max - cfg.a_min) / 2);
}

TEST(Inspect, EmptyReplayGivesZeros) {
  DdpgAgent agent(kDim, small_config(), 1);
  const Inspection i = inspect(agent);
  EXPECT_EQ(i.transitions, 0);
  EXPECT_EQ(i.demonstrations, 0);
  EXPECT_EQ(i.coast_share, 0.0);
  EXPECT_EQ(i.q_filter_pass, 0.0);
  EXPECT_EQ(i.mean_abs_dq_du, 0.0);
  EXPECT_DOUBLE_EQ(i.sigma_mps2, small_config().sigma0_mps2);
}

// Shares and means of the stored actions, over the replay and over its demonstrations, by hand.
TEST(Inspect, StoredActionsByHand) {
  DdpgAgent agent(kDim, small_config(), 2);
  const double actions[] = {0.0, 0.2, -0.3, 3.0, -5.0, 0.25};
  const bool demo[] = {true, false, true, true, false, false};
  for (int k = 0; k < 6; ++k) {
    const auto s = state_of(k);
    agent.remember(s, actions[k], -1.0, s, false, 1, demo[k]);
  }
  const Inspection i = inspect(agent);
  EXPECT_EQ(i.transitions, 6);
  EXPECT_EQ(i.demonstrations, 3);
  EXPECT_DOUBLE_EQ(i.coast_share, 3.0 / 6);       // 0, 0.2, 0.25
  EXPECT_DOUBLE_EQ(i.demo_coast_share, 1.0 / 3);  // 0 of 0, -0.3, 3
  EXPECT_NEAR(i.mean_abs_action_mps2, (0 + 0.2 + 0.3 + 3 + 5 + 0.25) / 6, 1e-12);
  EXPECT_NEAR(i.demo_mean_abs_action_mps2, (0 + 0.3 + 3) / 3, 1e-12);
  // the actor's distance to each stored action, and the q filter, from act() and q_value()
  double gap = 0, demo_gap = 0;
  int q_pass = 0;
  for (int k = 0; k < 6; ++k) {
    const auto s = state_of(k);
    const double mu = agent.act(s);
    const double g = std::abs(to_u(agent.config(), mu) - to_u(agent.config(), actions[k]));
    gap += g;
    if (demo[k]) {
      demo_gap += g;
      q_pass += agent.q_value(s, actions[k]) > agent.q_value(s, mu);
    }
  }
  EXPECT_NEAR(i.mean_actor_gap_u, gap / 6, 1e-12);
  EXPECT_NEAR(i.demo_mean_actor_gap_u, demo_gap / 3, 1e-12);
  EXPECT_DOUBLE_EQ(i.q_filter_pass, q_pass / 3.0);
}

// A demonstration of the actor's own action is no gap and never passes the q filter (strict >).
TEST(Inspect, TheActorsOwnActionsAreNoGapAndFailTheQFilter) {
  DdpgAgent agent(kDim, small_config(), 3);
  for (int k = 0; k < 9; ++k) {
    const auto s = state_of(k);
    agent.remember(s, agent.act(s), -1.0, s, false, 1, true);
  }
  const Inspection i = inspect(agent);
  EXPECT_EQ(i.demonstrations, 9);
  EXPECT_EQ(i.mean_actor_gap_u, 0.0);
  EXPECT_EQ(i.q_filter_pass, 0.0);
}

// The return filter compares the critic target: a terminal reward far above any Q passes, one far
// below fails, in every batch of the walk (10 demonstrations, batches of 4), under DDPG and TD3.
TEST(Inspect, ReturnFilterFollowsTheTargets) {
  for (const auto algorithm : {config::Algorithm::kDdpg, config::Algorithm::kTd3}) {
    DdpgAgent agent = agent_of(algorithm, 4);
    // high rewards at k = 0, 2, 3, 5, 6, 8, 9, 11; slots 5 and 11 are no demonstrations, so the
    // filter passes 6 of the 10
    for (int k = 0; k < 12; ++k) {
      const auto s = state_of(k);
      const bool high = k % 3 != 1;
      agent.remember(s, 1.0, high ? 1e6 : -1e6, s, true, 1, k != 5 && k != 11);
    }
    const Inspection i = inspect(agent);
    ASSERT_EQ(i.demonstrations, 10);
    EXPECT_DOUBLE_EQ(i.return_filter_pass, 6 / 10.0) << config::to_string(algorithm);
  }
}

TEST(Inspect, ActorAtEachLimit) {
  for (const double bias : {50.0, -50.0}) {
    DdpgAgent agent(kDim, small_config(), 5);
    Mlp<float>& actor = agent.actor();
    actor.bias(actor.num_layers() - 1).setConstant(static_cast<float>(bias));
    for (int k = 0; k < 5; ++k) {
      const auto s = state_of(k);
      agent.remember(s, 0.0, -1.0, s, false);
    }
    const Inspection i = inspect(agent);
    EXPECT_DOUBLE_EQ(i.actor_at_max_share, bias > 0 ? 1.0 : 0.0);
    EXPECT_DOUBLE_EQ(i.actor_at_min_share, bias > 0 ? 0.0 : 1.0);
    EXPECT_NEAR(i.mean_actor_gap_u, std::abs((bias > 0 ? 1.0 : -1.0) - to_u(agent.config(), 0.0)),
                1e-6);
  }
}

// The critic's pull by hand: the central difference at mu(s) of every slot, its mean and its median
// (20 slots: the mean of the two middle values); a critic that ignores the action (all zero) pulls
// with 0.
TEST(Inspect, CriticPullByHand) {
  DdpgAgent agent(kDim, small_config(), 6);
  for (int k = 0; k < 20; ++k) {
    const auto s = state_of(k);
    agent.remember(s, 0.5, -1.0, s, false);
  }
  Rng rng(7);
  randomize(agent.critic(), rng, 1.0);
  const DdpgConfig& cfg = agent.config();
  const double half = (cfg.a_max - cfg.a_min) / 2;
  std::vector<double> pulls;
  for (int k = 0; k < 20; ++k) {
    const auto s = state_of(k);
    const double mu = agent.act(s);
    const double lo = std::max(cfg.a_min, mu - 0.01), hi = std::min(cfg.a_max, mu + 0.01);
    pulls.push_back(std::abs(agent.q_value(s, hi) - agent.q_value(s, lo)) / (hi - lo) * half);
  }
  double sum = 0;
  for (double p : pulls) sum += p;
  std::sort(pulls.begin(), pulls.end());
  ASSERT_LT(pulls[9], pulls[10]) << "the two middle values must differ for the median to be tested";
  const Inspection pulled = inspect(agent);
  EXPECT_DOUBLE_EQ(pulled.mean_abs_dq_du, sum / 20);
  EXPECT_DOUBLE_EQ(pulled.median_abs_dq_du, (pulls[9] + pulls[10]) / 2);
  EXPECT_GT(pulled.median_abs_dq_du, 0.0);
  agent.critic().flat().setZero();
  const Inspection flat = inspect(agent);
  EXPECT_EQ(flat.mean_abs_dq_du, 0.0);
  EXPECT_EQ(flat.median_abs_dq_du, 0.0);
}

// Non-terminal demonstrations, where y bootstraps through the target networks (and under TD3 would
// take target-policy noise): each reward is set so that the noiseless y lands 0.1 above or below
// Q(s, mu(s)), so the filter passes exactly the ones set above. Target-policy noise would move y by
// more than that.
TEST(Inspect, ReturnFilterBootstrapsWithoutNoise) {
  for (const auto algorithm : {config::Algorithm::kDdpg, config::Algorithm::kTd3}) {
    DdpgAgent agent = agent_of(algorithm, 9);
    const DdpgConfig& cfg = agent.config();
    Rng rng(10);
    randomize(agent.critic(), rng, 1.0);
    randomize(agent.critic_target(), rng, 1.0);
    randomize(agent.critic2_target(), rng, 1.0);  // TD3's y takes the smaller of the two
    int demos = 0, above = 0;
    for (int k = 0; k < 22; ++k) {
      const auto s = state_of(k);
      const auto s_next = state_of(k + 1);
      const double a = uniform(rng, cfg.a_min, cfg.a_max);
      // y with reward 0, from a batch of this one transition
      Batch one;
      one.resize(1, kDim);
      std::copy(s.begin(), s.end(), one.states.begin());
      std::copy(s_next.begin(), s_next.end(), one.next_states.begin());
      one.actions[0] = a;
      one.rewards[0] = 0.0;
      one.dones[0] = 0;
      one.steps[0] = 1;
      const double y0 = agent.targets(one, std::vector<double>{0.0})[0];
      const double margin = k % 3 == 0 ? 0.1 : -0.1;
      const double reward = (agent.q_value(s, agent.act(s)) - y0 + margin) / cfg.reward_scale;
      const bool demo = k % 4 != 3;
      demos += demo;
      above += demo && margin > 0;
      agent.remember(s, a, reward, s_next, false, 1, demo);
    }
    const Inspection i = inspect(agent);
    ASSERT_EQ(i.demonstrations, demos);
    ASSERT_GT(above, 0);
    EXPECT_DOUBLE_EQ(i.return_filter_pass, double(above) / double(demos))
        << config::to_string(algorithm);
  }
}

// Nothing is drawn and nothing kept: the agent is unchanged, and a second call gives the same.
TEST(Inspect, LeavesTheAgentAsItWas) {
  DdpgAgent agent(kDim, small_config(), 8);
  for (int k = 0; k < 30; ++k) {
    const auto s = state_of(k);
    agent.remember(s, agent.explore(s), -std::abs(k - 15.0), state_of(k + 1), k % 6 == 5, 1,
                   k % 2 == 0);
  }
  for (int k = 0; k < 5; ++k) agent.learn();
  const DdpgAgent before = agent;
  const Inspection a = inspect(agent);
  EXPECT_TRUE(agent == before);
  const Inspection b = inspect(agent);
  EXPECT_EQ(a.return_filter_pass, b.return_filter_pass);
  EXPECT_EQ(a.mean_abs_dq_du, b.mean_abs_dq_du);
  EXPECT_EQ(a.demo_mean_actor_gap_u, b.demo_mean_actor_gap_u);
  EXPECT_EQ(a.updates, 5u);
  // the next update is the one it would have been
  DdpgAgent twin = before;
  EXPECT_EQ(agent.learn(), twin.learn());
  EXPECT_TRUE(agent == twin);
}

}  // namespace
}  // namespace rampmerge::agent
