// TD3 (Fujimoto et al. 2018) in the agent: the clipped double-Q target with target-policy
// smoothing, checked by hand on a one-unit network; delayed actor and target updates; bit-exact
// checkpoints; and n-step transitions. Also a DDPG checkpoint of format 2 (before TD3) still reads.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "agent/ddpg_agent.hpp"
#include "agent/n_step.hpp"
#include "agent_test_util.hpp"
#include "core/error.hpp"

namespace rampmerge::agent {
namespace {

using Agent = BasicDdpgAgent<double>;

DdpgConfig td3_config() {
  DdpgConfig cfg = testing::paper_config();
  cfg.algorithm = Algorithm::kTd3;
  return cfg;
}

// A network with one hidden unit: out = v * relu(w . x + b) + c (weights in pack order: w
// column by column, then b; then v, then c).
void set_one_unit(Agent::Net& net, std::vector<double> w, double b, double v, double c) {
  std::vector<double> p = w;
  p.push_back(b);
  p.push_back(v);
  p.push_back(c);
  ASSERT_EQ(int(p.size()), net.num_parameters());
  net.unpack(p, net.flat());
}

// State dimension 1, hidden {1}: every number of the target can be written down.
TEST(Td3, ClippedDoubleQTargetWithSmoothingByHand) {
  DdpgConfig cfg = td3_config();
  cfg.hidden = {1};
  cfg.batch_size = 3;
  cfg.reward_scale = 1e-3;
  cfg.gamma = 0.9;
  cfg.target_noise_clip_mps2 = 2.25;  // m/s^2; the half range is 4.5, so +-0.5 in tanh units
  Agent agent(1, cfg, 1);
  set_one_unit(agent.actor_target(), {1.0}, 0.0, 0.5, 0.0);         // u' = tanh(0.5 relu(s'))
  set_one_unit(agent.critic_target(), {1.0, 1.0}, 0.0, 2.0, 0.1);   // Q1' = 2 relu(s' + u) + 0.1
  set_one_unit(agent.critic2_target(), {0.5, 0.5}, 0.0, 1.0, 0.0);  // Q2' = relu(s'/2 + u/2)

  Batch b;
  b.resize(3, 1);
  b.next_states = {0.8f, 0.8f, -0.4f};
  b.states = {0.0f, 0.0f, 0.0f};
  b.actions = {0.0, 0.0, 0.0};
  b.rewards = {-2.0, 1000.0, -1e5};
  b.dones = {0, 0, 1};
  // sample 0: noise 10 m/s^2 clips to +2.25; sample 1: -0.9 m/s^2 (-0.2 in tanh units); sample 2 is
  // terminal
  const std::vector<double> noise{10.0, -0.9, 3.0};
  const std::vector<double> y = agent.targets(b, noise);

  const double s1 = double(0.8f);
  const double u = std::tanh(0.5 * s1);
  auto target = [&](double r, double u_smoothed, double s) {
    const double q1 = 2.0 * std::max(0.0, s + u_smoothed) + 0.1;
    const double q2 = std::max(0.0, 0.5 * s + 0.5 * u_smoothed);
    return r * 1e-3 + 0.9 * std::min(q1, q2);
  };
  EXPECT_NEAR(y[0], target(-2.0, std::min(1.0, u + 0.5), s1), 1e-12);
  EXPECT_NEAR(y[1], target(1000.0, u - 0.2, s1), 1e-12);
  EXPECT_NEAR(y[2], -1e5 * 1e-3, 1e-12);  // done: nothing bootstrapped
  // Q2' is the smaller one here, and the clip matters: without it sample 0 would saturate
  EXPECT_LT(std::max(0.0, 0.5 * s1 + 0.5 * std::min(1.0, u + 0.5)),
            2.0 * std::max(0.0, s1 + std::min(1.0, u + 0.5)) + 0.1);
  EXPECT_GT(u + 10.0 / 4.5, 1.0);

  // DDPG ignores the noise and takes its one target critic
  DdpgConfig dcfg = cfg;
  dcfg.algorithm = Algorithm::kDdpg;
  Agent ddpg(1, dcfg, 1);
  set_one_unit(ddpg.actor_target(), {1.0}, 0.0, 0.5, 0.0);
  set_one_unit(ddpg.critic_target(), {1.0, 1.0}, 0.0, 2.0, 0.1);
  EXPECT_NEAR(ddpg.targets(b, noise)[0], -2.0 * 1e-3 + 0.9 * (2.0 * (s1 + u) + 0.1), 1e-12);
}

// Every policy_delay-th update moves the actor and every target network; the others only the
// two critics.
TEST(Td3, ActorAndTargetsUpdateEveryPolicyDelaySteps) {
  DdpgConfig cfg = td3_config();
  cfg.policy_delay = 3;
  Agent agent(4, cfg, 2);
  Rng rng(3);
  for (int k = 1; k <= 7; ++k) {
    const Agent before = agent;
    const UpdateStats st = agent.update(testing::random_batch(rng, cfg.batch_size, 4));
    const bool delayed_step = k % 3 == 0;
    EXPECT_EQ(st.actor_updated, delayed_step) << k;
    EXPECT_FALSE(agent.critic() == before.critic()) << k;
    EXPECT_FALSE(agent.critic2() == before.critic2()) << k;
    EXPECT_EQ(agent.actor() == before.actor(), !delayed_step) << k;
    EXPECT_EQ(agent.actor_target() == before.actor_target(), !delayed_step) << k;
    EXPECT_EQ(agent.critic_target() == before.critic_target(), !delayed_step) << k;
    EXPECT_EQ(agent.critic2_target() == before.critic2_target(), !delayed_step) << k;
    if (!delayed_step) {
      EXPECT_EQ(st.actor_loss, 0.0);
    }
  }
  EXPECT_EQ(agent.updates(), 7u);
}

// The two critics start apart (their own init engine) and regress on one target.
TEST(Td3, TwinCriticsDifferAndDdpgEnginesAreUntouched) {
  const Agent td3(4, td3_config(), 5);
  EXPECT_FALSE(td3.critic() == td3.critic2());
  // DDPG with the same seed builds the same actor and critic as TD3: the second critic draws
  // from an engine of its own
  const Agent ddpg(4, testing::paper_config(), 5);
  EXPECT_TRUE(ddpg.actor() == td3.actor());
  EXPECT_TRUE(ddpg.critic() == td3.critic());
}

TEST(Td3, CheckpointRoundTripIsBitExactAndContinuesIdentically) {
  DdpgConfig cfg = td3_config();
  cfg.replay_capacity = 500;
  cfg.target_noise_mps2 = 0.7;
  cfg.policy_delay = 2;
  DdpgAgent a(5, cfg, 8);
  Rng env(9);
  auto drive = [](DdpgAgent& agent, Rng& e, int steps) {
    std::vector<float> s(5), sn(5);
    for (int t = 0; t < steps; ++t) {
      for (auto& v : s) v = float(uniform(e, -1, 1));
      for (auto& v : sn) v = float(uniform(e, -1, 1));
      const double act = agent.explore(s);
      agent.remember(s, act, -std::abs(act), sn, t % 11 == 10, 1 + t % 3);
      agent.learn();
      agent.decay_noise();
    }
  };
  drive(a, env,
        301);  // an odd number of updates: the restored agent must know where it is in the delay
  BinaryWriter w;
  a.save(w);
  const std::string bytes = w.bytes();
  BinaryReader r(bytes, "td3 section");
  DdpgAgent b = DdpgAgent::restore(r);
  EXPECT_TRUE(b == a);
  EXPECT_TRUE(b.td3());
  EXPECT_EQ(b.config().target_noise_mps2, 0.7);
  EXPECT_EQ(b.replay().steps(7), a.replay().steps(7));
  Rng e1(10), e2(10);
  drive(a, e1, 100);
  drive(b, e2, 100);
  EXPECT_TRUE(b == a);
  // a TD3 section does not load into a DDPG agent, and says why
  DdpgConfig dcfg = cfg;
  dcfg.algorithm = Algorithm::kDdpg;
  DdpgAgent d(5, dcfg, 8);
  BinaryReader r2(bytes, "td3 section");
  try {
    d.load(r2);
    FAIL();
  } catch (const CheckpointError& e) {
    EXPECT_THAT(std::string(e.what()),
                ::testing::HasSubstr("wrong algorithm: td3 in the file, ddpg here"))
        << e.what();
  }
}

// tests/agent/data/ddpg_format2.agent was written by the build before TD3 (agent format 2): a
// DDPG agent with state_dim 3, hidden {4, 3}, replay 40, batch 8, penalty 0.25, after 60 steps.
// Its .expect file holds what that build computed from it.
TEST(Td3, AFormat2DdpgSectionStillReads) {
  const std::string dir = std::string(RAMPMERGE_SOURCE_DIR) + "/tests/agent/data/";
  std::ifstream in(dir + "ddpg_format2.agent", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  BinaryReader r(bytes, "ddpg_format2.agent");
  const DdpgAgent a = DdpgAgent::restore(r);
  EXPECT_FALSE(a.td3());
  EXPECT_EQ(a.config().hidden, (std::vector<int>{4, 3}));
  EXPECT_EQ(a.config().actor_saturation_penalty, 0.25);
  EXPECT_EQ(a.config().sigma_min_mps2, 0.0);
  EXPECT_EQ(a.replay().size(), 40);
  for (int i = 0; i < 40; ++i) EXPECT_EQ(a.replay().steps(i), 1) << i;

  std::ifstream ex(dir + "ddpg_format2.expect");
  std::string key, value;
  std::vector<double> acts;
  const float states[3][3] = {{0.1f, -0.2f, 0.3f}, {-0.9f, 0.5f, 0.0f}, {1.0f, 1.0f, -1.0f}};
  while (ex >> key >> value) {
    const double v = std::strtod(value.c_str(), nullptr);
    if (key == "updates") {
      EXPECT_EQ(a.updates(), uint64_t(v));
    } else if (key == "replay") {
      EXPECT_EQ(a.replay().size(), int(v));
    } else if (key == "sigma") {
      EXPECT_EQ(a.sigma(), v);
    } else if (key == "act") {
      acts.push_back(v);
    } else if (key == "q") {
      EXPECT_NEAR(a.q_value(std::span<const float>(states[0], 3), 1.5), v, 1e-6);
    }
  }
  ASSERT_EQ(acts.size(), 3u);
  // (the build that wrote it may have rounded a float sum differently: 1e-6 m/s^2)
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(a.act(std::span<const float>(states[i], 3)), acts[size_t(i)], 1e-6);

  // saved again, it is today's format and reads back equal
  BinaryWriter w;
  a.save(w);
  const std::string again = w.bytes();
  BinaryReader r2(again, "resaved");
  EXPECT_TRUE(DdpgAgent::restore(r2) == a);
}

// A k-step transition bootstraps with gamma^k.
TEST(NStep, TargetsBootstrapWithGammaToTheK) {
  DdpgConfig cfg = testing::paper_config();
  cfg.gamma = 0.9;
  Agent agent(3, cfg, 4);
  Rng rng(5);
  Batch b = testing::random_batch(rng, 4, 3, false);
  b.dones = {0, 0, 0, 1};
  b.steps = {1, 1, 1, 1};
  const auto y1 = agent.targets(b, {});
  b.steps = {1, 3, 5, 3};
  const auto yk = agent.targets(b, {});
  EXPECT_EQ(yk[0], y1[0]);
  const double boot = (y1[1] - b.rewards[1] * cfg.reward_scale) / 0.9;  // Q'(s', mu'(s'))
  EXPECT_NEAR(yk[1], b.rewards[1] * cfg.reward_scale + 0.9 * 0.9 * 0.9 * boot, 1e-12);
  const double boot2 = (y1[2] - b.rewards[2] * cfg.reward_scale) / 0.9;
  EXPECT_NEAR(yk[2], b.rewards[2] * cfg.reward_scale + std::pow(0.9, 5) * boot2, 1e-12);
  EXPECT_EQ(yk[3], y1[3]);  // done: no bootstrap whatever k
}

struct Emitted {
  std::vector<float> s0;
  double a0, ret;
  std::vector<float> s1;
  bool done;
  int k;
};

std::vector<Emitted> feed(NStepReturns& n, const std::vector<double>& rewards, int terminal_at,
                          int truncated_at = -1) {
  std::vector<Emitted> out;
  for (int t = 0; t < int(rewards.size()); ++t) {
    const std::vector<float> s{float(t)}, sn{float(t + 1)};
    n.add(s, 10.0 + t, rewards[size_t(t)], sn, t == terminal_at, t == truncated_at,
          [&](std::span<const float> s0, double a0, double ret, std::span<const float> s1,
              bool done, int k) {
            out.push_back({{s0.begin(), s0.end()}, a0, ret, {s1.begin(), s1.end()}, done, k});
          });
  }
  return out;
}

TEST(NStep, WindowsOfNAndTheRestAtTheEnd) {
  NStepReturns three(3, 0.5, 1);
  const auto e = feed(three, {1, 2, 4, 8, 16}, 4);
  ASSERT_EQ(e.size(), 5u);
  // steps 0 and 1 complete their windows at steps 2 and 3
  EXPECT_EQ(e[0].s0[0], 0.0f);
  EXPECT_EQ(e[0].a0, 10.0);
  EXPECT_EQ(e[0].ret, 1 + 0.5 * 2 + 0.25 * 4);
  EXPECT_EQ(e[0].s1[0], 3.0f);
  EXPECT_EQ(e[0].k, 3);
  EXPECT_FALSE(e[0].done);
  EXPECT_EQ(e[1].ret, 2 + 0.5 * 4 + 0.25 * 8);
  EXPECT_EQ(e[1].s1[0], 4.0f);
  // the terminal step flushes 2, 3 and 4 with what remains of their windows
  EXPECT_EQ(e[2].ret, 4 + 0.5 * 8 + 0.25 * 16);
  EXPECT_EQ(e[3].ret, 8 + 0.5 * 16);
  EXPECT_EQ(e[3].k, 2);
  EXPECT_EQ(e[4].ret, 16);
  EXPECT_EQ(e[4].k, 1);
  for (size_t i = 2; i < 5; ++i) {
    EXPECT_TRUE(e[i].done);
    EXPECT_EQ(e[i].s1[0], 5.0f);
  }
  EXPECT_EQ(three.pending(), 0);
}

// An end from outside the vehicle flushes the window too, with the same returns, but its
// transitions are not terminal: their targets bootstrap from the last next state.
TEST(NStep, ATruncatedEndFlushesTheWindowWithoutEndingTheValue) {
  NStepReturns three(3, 0.5, 1), same(3, 0.5, 1);
  const auto e = feed(three, {1, 2, 4, 8, 16}, -1, 4);
  const auto t = feed(same, {1, 2, 4, 8, 16}, 4);
  ASSERT_EQ(e.size(), 5u);
  ASSERT_EQ(t.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(e[i].ret, t[i].ret) << i;
    EXPECT_EQ(e[i].k, t[i].k) << i;
    EXPECT_EQ(e[i].s1, t[i].s1) << i;
    EXPECT_FALSE(e[i].done) << i;
  }
  EXPECT_EQ(e[4].k, 1);
  EXPECT_EQ(three.pending(), 0);
  // terminal wins over truncated when both are given
  NStepReturns both(2, 0.5, 1);
  std::vector<bool> done;
  const std::vector<float> s{0.0f}, sn{1.0f};
  both.add(s, 0.0, 1.0, sn, true, true,
           [&](auto, double, double, auto, bool d, int) { done.push_back(d); });
  ASSERT_EQ(done.size(), 1u);
  EXPECT_TRUE(done[0]);
}

TEST(NStep, OneStepIsThePlainTransitionBitForBit) {
  NStepReturns one(1, 0.9, 1);
  const auto e = feed(one, {-0.0, 3.25, -1e5}, 2);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_TRUE(std::signbit(e[0].ret));  // -0.0 stays -0.0, as the 1-step replay stored it
  EXPECT_EQ(e[1].ret, 3.25);
  EXPECT_EQ(e[1].k, 1);
  EXPECT_TRUE(e[2].done);
  // clear() forgets a window that did not end
  NStepReturns four(4, 0.9, 1);
  feed(four, {1, 2}, -1);
  EXPECT_EQ(four.pending(), 2);
  four.clear();
  EXPECT_EQ(four.pending(), 0);
}

}  // namespace
}  // namespace rampmerge::agent
