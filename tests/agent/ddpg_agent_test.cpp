#include "agent/ddpg_agent.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "agent_test_util.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace rampmerge::agent {
namespace {

namespace fs = std::filesystem;

std::vector<float> random_state(Rng& rng, int n) {
  std::vector<float> s(static_cast<size_t>(n));
  for (auto& v : s) v = static_cast<float>(uniform(rng, -1.0, 1.0));
  return s;
}

// Drives an agent as the trainer does: explore, remember, learn, decay; the environment is a
// deterministic function of the step and env_rng.
template <class Agent>
void drive(Agent& agent, Rng& env_rng, int steps) {
  const int d = agent.state_dim();
  std::vector<float> s = random_state(env_rng, d);
  for (int t = 0; t < steps; ++t) {
    const double a = agent.explore(s);
    std::vector<float> sn = random_state(env_rng, d);
    const bool done = t % 17 == 16;
    const double r = -std::abs(a) + (done ? (t % 2 ? 1e3 : -1e5) : 0.0);
    agent.remember(s, a, r, sn, done);
    agent.learn();
    agent.decay_noise();
    s = done ? random_state(env_rng, d) : sn;
  }
}

TEST(DdpgAgent, ActIsDeterministicAndInsideTheActionRange) {
  DdpgConfig cfg = testing::paper_config();
  DdpgAgent agent(6, cfg, 1);
  Rng rng(2);
  for (int i = 0; i < 100; ++i) {
    const auto s = random_state(rng, 6);
    const double a = agent.act(s);
    EXPECT_GE(a, cfg.a_min);
    EXPECT_LE(a, cfg.a_max);
    EXPECT_EQ(a, agent.act(s));
  }
  // a fresh actor outputs almost exactly the middle of the range (final layer +-3e-3)
  EXPECT_NEAR(agent.act(random_state(rng, 6)), -0.5, 0.1);
}

// learner.action_margin widens the tanh output's map by that share of the half-range on each side,
// then clips: the same actor's action is mid + (1 + margin) (a - mid), clipped, so that an actor
// near saturation reaches a limit exactly, which a tanh onto [a_min, a_max] never does.
TEST(DdpgAgent, ActionMarginWidensTheMapAndClipsToTheRange) {
  using Agent = BasicDdpgAgent<double>;
  DdpgConfig cfg = testing::paper_config();
  Agent plain(6, cfg, 1);
  cfg.action_margin = 0.1;
  Agent wide(6, cfg, 1);
  Rng wrng(3);
  testing::randomize(plain.actor(), wrng, 0.8);  // outputs across the whole range, some saturated
  wide.actor().flat() = plain.actor().flat();
  const double mid = 0.5 * (cfg.a_max + cfg.a_min);
  Rng rng(2);
  int at_min = 0, at_max = 0, inside = 0, plain_at_limit = 0;
  for (int i = 0; i < 400; ++i) {
    const auto s = random_state(rng, 6);
    const double a = plain.act(s), w = wide.act(s);
    EXPECT_DOUBLE_EQ(w, std::clamp(mid + 1.1 * (a - mid), cfg.a_min, cfg.a_max));
    at_min += w == cfg.a_min;
    at_max += w == cfg.a_max;
    inside += w > cfg.a_min && w < cfg.a_max;
    plain_at_limit += a == cfg.a_min || a == cfg.a_max;
  }
  EXPECT_GT(at_min, 0);
  EXPECT_GT(at_max, 0);
  EXPECT_GT(inside, 100) << at_min << " " << at_max << " " << plain_at_limit;
  EXPECT_LT(plain_at_limit, at_min + at_max);  // the margin reaches the limits more often
  cfg.action_margin = 1.5;
  EXPECT_THROW(Agent(6, cfg, 1), ConfigError);
}

TEST(DdpgAgent, ExploreAddsClippedGaussianNoiseAndDoesNotDecay) {
  DdpgConfig cfg = testing::paper_config();
  cfg.sigma0_mps2 = 100.0;
  DdpgAgent agent(4, cfg, 3);
  Rng rng(4);
  const auto s = random_state(rng, 4);
  int at_min = 0, at_max = 0;
  for (int i = 0; i < 1000; ++i) {
    const double a = agent.explore(s);
    ASSERT_GE(a, cfg.a_min);
    ASSERT_LE(a, cfg.a_max);
    at_min += a == cfg.a_min;
    at_max += a == cfg.a_max;
  }
  EXPECT_GT(at_min, 400);
  EXPECT_GT(at_max, 400);
  EXPECT_EQ(agent.sigma(), 100.0);
  agent.decay_noise();
  EXPECT_EQ(agent.sigma(), 100.0 * cfg.sigma_decay);

  // the noise has sigma's spread around act()
  DdpgConfig small = testing::paper_config();
  small.sigma0_mps2 = 0.5;
  DdpgAgent b(4, small, 3);
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const double e = b.explore(s) - b.act(s);
    sum += e;
    sum2 += e * e;
  }
  EXPECT_NEAR(sum / 20000, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(sum2 / 20000), 0.5, 0.02);
}

TEST(DdpgAgent, LearnWaitsForAFullBatch) {
  DdpgConfig cfg = testing::paper_config();
  DdpgAgent agent(5, cfg, 5);
  Rng rng(6);
  for (int i = 0; i < cfg.batch_size - 1; ++i) {
    agent.remember(random_state(rng, 5), 0.0, -1.0, random_state(rng, 5), false);
    const DdpgAgent before = agent;
    EXPECT_FALSE(agent.learn().has_value());
    EXPECT_TRUE(agent == before);
  }
  agent.remember(random_state(rng, 5), 0.0, -1.0, random_state(rng, 5), false);
  const auto stats = agent.learn();
  ASSERT_TRUE(stats.has_value());
  EXPECT_GT(stats->critic_loss, 0.0);
  EXPECT_EQ(agent.updates(), 1u);
}

// The critic's loss is the mean squared TD error against the target networks, on scaled rewards,
// with no bootstrap after a terminal transition. Recomputed here sample by sample.
TEST(DdpgAgent, CriticLossUsesTargetNetworksRewardScaleAndDone) {
  using Agent = BasicDdpgAgent<double>;
  for (bool normalized : {true, false}) {
    DdpgConfig cfg = testing::paper_config();
    cfg.reward_scale = 2e-3;
    cfg.critic_normalized_action = normalized;
    Agent agent(6, cfg, 7);
    Rng rng(8);
    // make online and target networks differ
    testing::randomize(agent.actor(), rng, 0.3);
    testing::randomize(agent.critic(), rng, 0.3);
    agent.update(testing::random_batch(rng, 32, 6));
    testing::randomize(agent.critic(), rng, 0.3);
    const Batch batch = testing::random_batch(rng, 32, 6);

    const double a_mid = 0.5 * (cfg.a_max + cfg.a_min), a_half = 0.5 * (cfg.a_max - cfg.a_min);
    auto critic_input = [&](double u) { return normalized ? u : a_mid + a_half * u; };
    Agent::Vector scratch;
    double expected = 0.0;
    for (int j = 0; j < 32; ++j) {
      std::vector<double> s(6), sn(6), x(7), xn(7);
      for (int i = 0; i < 6; ++i) {
        s[i] = batch.states[j * 6 + i];
        sn[i] = batch.next_states[j * 6 + i];
      }
      double u_next = 0.0;
      agent.actor_target().forward_one(sn, std::span<double>(&u_next, 1), scratch);
      std::copy(sn.begin(), sn.end(), xn.begin());
      xn[6] = critic_input(u_next);
      double q_next = 0.0;
      agent.critic_target().forward_one(xn, std::span<double>(&q_next, 1), scratch);
      const double y =
          batch.rewards[j] * cfg.reward_scale + (batch.dones[j] ? 0.0 : cfg.gamma * q_next);
      std::copy(s.begin(), s.end(), x.begin());
      x[6] = critic_input((batch.actions[j] - a_mid) / a_half);
      double q = 0.0;
      agent.critic().forward_one(x, std::span<double>(&q, 1), scratch);
      expected += (q - y) * (q - y) / 32.0;
    }
    EXPECT_NEAR(agent.critic_loss(batch), expected, 1e-12 * std::max(1.0, expected));
  }
}

TEST(DdpgAgent, ActorLossIsMinusMeanQOfTheGreedyAction) {
  using Agent = BasicDdpgAgent<double>;
  DdpgConfig cfg = testing::paper_config();
  Agent agent(5, cfg, 9);
  Rng rng(10);
  testing::randomize(agent.actor(), rng, 0.5);
  testing::randomize(agent.critic(), rng, 0.5);
  const Batch batch = testing::random_batch(rng, 20, 5);
  double mean_q = 0.0;
  for (int j = 0; j < 20; ++j) {
    const std::span<const float> s(batch.states.data() + j * 5, 5);
    mean_q += agent.q_value(s, agent.act(s)) / 20.0;
  }
  EXPECT_NEAR(agent.actor_loss(batch), -mean_q, 1e-12);
}

// The failure the saturation penalty is for: an actor whose tanh output sits at a bound in float
// gets exactly zero gradient from the critic and never moves again; with the penalty it comes
// back inside the range, driven by the same batches.
TEST(DdpgAgent, SaturationPenaltyBringsAPinnedActorBack) {
  DdpgConfig plain = testing::paper_config();
  DdpgConfig penalized = testing::paper_config();
  penalized.actor_saturation_penalty = 1e-3;
  DdpgAgent frozen(6, plain, 21);
  DdpgAgent recovering(6, penalized, 21);
  for (DdpgAgent* a : {&frozen, &recovering}) {
    auto& actor = a->actor();
    actor.bias(actor.num_layers() - 1)(0) = -12.0f;  // tanh(-12) == -1 in float: full braking
  }
  Rng rng(22);
  const std::vector<float> s = random_state(rng, 6);
  ASSERT_EQ(frozen.act(s), plain.a_min);
  ASSERT_EQ(recovering.act(s), penalized.a_min);
  const auto before = frozen.actor().flat();
  for (int k = 0; k < 3000; ++k) {
    const Batch batch = testing::random_batch(rng, plain.batch_size, 6);
    frozen.update(batch);
    recovering.update(batch);
  }
  EXPECT_TRUE(frozen.actor().flat() == before) << "the critic's gradient is zero at saturation";
  EXPECT_EQ(frozen.act(s), plain.a_min);
  EXPECT_GT(recovering.act(s), penalized.a_min + 0.1);
  EXPECT_LT(recovering.act(s), penalized.a_max);
}

// A paper-config agent in double with random networks, and one with the same networks built with
// `changed` (state_dim 5).
std::pair<BasicDdpgAgent<double>, BasicDdpgAgent<double>> same_networks(const DdpgConfig& changed,
                                                                        Rng& rng) {
  std::pair<BasicDdpgAgent<double>, BasicDdpgAgent<double>> p{
      BasicDdpgAgent<double>(5, testing::paper_config(), 9), BasicDdpgAgent<double>(5, changed, 9)};
  testing::randomize(p.first.actor(), rng, 0.5);
  testing::randomize(p.first.critic(), rng, 0.5);
  p.second.actor() = p.first.actor();
  p.second.critic() = p.first.critic();
  return p;
}

// With the penalty, the actor loss adds lambda * mean(log cosh z) to -mean Q.
TEST(DdpgAgent, ActorLossAddsTheSaturationPenalty) {
  DdpgConfig cfg = testing::paper_config();
  cfg.actor_saturation_penalty = 0.25;
  Rng rng(10);
  auto [plain, penalized] = same_networks(cfg, rng);
  const Batch batch = testing::random_batch(rng, 20, 5);
  double log_cosh = 0.0;
  for (int j = 0; j < 20; ++j) {
    const std::span<const float> st(batch.states.data() + j * 5, 5);
    const double u = (plain.act(st) - (cfg.a_min + cfg.a_max) / 2) / ((cfg.a_max - cfg.a_min) / 2);
    log_cosh += std::log(std::cosh(std::atanh(u))) / 20.0;
  }
  EXPECT_NEAR(penalized.actor_loss(batch), plain.actor_loss(batch) + 0.25 * log_cosh, 1e-9);
}

// The cloning term, without its weight, that the actor loss should add on `batch`: (1/n) sum
// (u - u_a)^2 over the demonstrations whose reference ref(j, state, action) beats Q(s, mu(s)).
struct Cloning {
  double term = 0.0;
  int kept = 0, dropped = 0;
};
template <class Ref>
Cloning expected_cloning(const BasicDdpgAgent<double>& agent, const Batch& batch, Ref ref) {
  const DdpgConfig& cfg = agent.config();
  const double half = (cfg.a_max - cfg.a_min) / 2, mid = (cfg.a_max + cfg.a_min) / 2;
  const int n = batch.size(), d = batch.state_dim;
  Cloning c;
  for (int j = 0; j < n; ++j) {
    if (!batch.demos[size_t(j)]) continue;
    const std::span<const float> st(batch.states.data() + j * d, size_t(d));
    const double a = batch.actions[size_t(j)], mu = agent.act(st);
    if (ref(j, st, a) > agent.q_value(st, mu)) {
      c.term += std::pow((mu - mid) / half - (a - mid) / half, 2) / n;
      ++c.kept;
    } else {
      ++c.dropped;
    }
  }
  return c;
}

// With bc_weight, the actor loss adds bc_weight * (1/n) sum (u - u_a)^2 over the demonstrations
// whose stored action the critic rates above the actor's (the Q filter), or whose critic target
// does (the return filter); other samples, and demonstrations the filter drops, add nothing.
TEST(DdpgAgent, BehaviourCloningAddsTheQFilteredImitationLoss) {
  DdpgConfig cfg = testing::paper_config();
  cfg.bc_weight = 0.7;
  Rng rng(10);
  auto [plain, cloning] = same_networks(cfg, rng);
  Batch batch = testing::random_batch(rng, 30, 5);
  // no demonstration: the plain loss
  EXPECT_EQ(cloning.actor_loss(batch), plain.actor_loss(batch));
  batch.demos.assign(30, 0);
  for (size_t j = 0; j < 30; j += 3) batch.demos[j] = 1;
  const Cloning by_q = expected_cloning(
      plain, batch,
      [&q = plain](int, std::span<const float> st, double a) { return q.q_value(st, a); });
  ASSERT_GT(by_q.kept, 0);
  ASSERT_GT(by_q.dropped, 0);  // the filter is exercised both ways
  EXPECT_NEAR(cloning.actor_loss(batch), plain.actor_loss(batch) + 0.7 * by_q.term, 1e-9);

  // the return filter compares the critic target y instead of Q(s, a): returns of both signs,
  // so that it keeps some demonstrations and drops others
  for (size_t j = 0; j < 30; ++j) batch.rewards[j] = (j / 3) % 2 ? 3000.0 : -3000.0;
  cfg.bc_filter = config::BcFilter::kReturn;
  BasicDdpgAgent<double> by_return(5, cfg, 9);
  by_return.actor() = plain.actor();
  by_return.critic() = plain.critic();
  by_return.actor_target() = plain.actor_target();
  by_return.critic_target() = plain.critic_target();
  const std::vector<double> y = plain.targets(batch, std::vector<double>(30, 0.0));
  const Cloning by_y = expected_cloning(
      plain, batch, [&y](int j, std::span<const float>, double) { return y[size_t(j)]; });
  ASSERT_GT(by_y.kept, 0);
  ASSERT_GT(by_y.dropped, 0);
  ASSERT_NE(by_y.term, by_q.term) << "the two filters keep other samples here";
  EXPECT_NEAR(by_return.actor_loss(batch), plain.actor_loss(batch) + 0.7 * by_y.term, 1e-9);
  // the flags mean nothing at bc_weight 0
  Batch none = batch;
  none.demos.clear();
  EXPECT_EQ(plain.actor_loss(batch), plain.actor_loss(none));
}

// The Q filter decides where cloning acts. Critic Q(s, a) = slope * (u + 1), u the action in tanh
// units, and every sample a demonstration of a_max: with slope > 0 the critic prefers the teacher's
// action, and cloning pulls the actor up harder than the critic alone; with slope < 0 it prefers
// the actor's own, and the agent learns bit for bit as one without cloning.
TEST(DdpgAgent, BehaviourCloningActsOnlyWhereTheQFilterPasses) {
  for (const double slope : {1.0, -1.0}) {
    DdpgConfig cfg = testing::paper_config();
    cfg.critic_lr = 1e-12;  // the critic keeps its slope through the updates
    DdpgAgent plain(4, cfg, 3);
    cfg.bc_weight = 5.0;
    DdpgAgent cloning(4, cfg, 3);
    for (DdpgAgent* agent : {&plain, &cloning}) {
      auto& q = agent->critic();
      q.flat().setZero();
      // a path through the hidden layers for the action input (column 4), ReLU-free for u > -1
      q.weight(0)(0, 4) = 1.0f;
      q.bias(0)(0) = 1.0f;
      for (int l = 1; l + 1 < q.num_layers(); ++l) q.weight(l)(0, 0) = 1.0f;
      q.weight(q.num_layers() - 1)(0, 0) = static_cast<float>(slope);
    }
    Rng rng(4);
    const std::vector<float> s = random_state(rng, 4);
    Batch batch;
    batch.resize(cfg.batch_size, 4);
    for (int j = 0; j < cfg.batch_size; ++j) {
      std::copy(s.begin(), s.end(), batch.states.begin() + j * 4);
      std::copy(s.begin(), s.end(), batch.next_states.begin() + j * 4);
      batch.actions[size_t(j)] = cfg.a_max;
      batch.demos[size_t(j)] = 1;
    }
    ASSERT_LT(plain.act(s), cfg.a_max - 1.0);
    DdpgAgent::Vector gp, gc;
    plain.actor_gradient(batch, gp);
    cloning.actor_gradient(batch, gc);
    // the output bias's gradient (the networks' flat() layout)
    auto out_bias = [&](const DdpgAgent::Vector& g) {
      auto net = plain.actor();
      net.flat() = g;
      return net.bias(net.num_layers() - 1)(0);
    };
    if (slope > 0) {
      ASSERT_LT(out_bias(gp), 0.0f) << "the critic alone pulls the action up";
      EXPECT_LT(out_bias(gc), out_bias(gp)) << "cloning pulls it up harder";
    } else {
      EXPECT_TRUE(gc == gp);
      for (int k = 0; k < 50; ++k) {
        plain.update(batch);
        cloning.update(batch);
      }
      EXPECT_TRUE(cloning.actor().flat() == plain.actor().flat());
    }
  }
}

// update() is: one Adam step on the critic gradient, one Adam step on the actor gradient taken
// through the updated critic, then soft target updates. On Adam's first step the change of each
// parameter is -lr g / (|g| + eps).
// reseed_streams gives a rank its own exploration and sampling around the same networks.
TEST(DdpgAgent, ReseedStreamsChangesTheDrawsNotTheNetworks) {
  DdpgConfig cfg = testing::paper_config();
  DdpgAgent a(6, cfg, 3), b(6, cfg, 3);
  Rng env(4);
  drive(a, env, 50);
  b = a;
  b.reseed_streams(99);
  EXPECT_EQ(b.actor().flat(), a.actor().flat());
  EXPECT_EQ(b.critic().flat(), a.critic().flat());
  EXPECT_EQ(b.sigma(), a.sigma());
  const std::vector<float> s(6, 0.1f);
  EXPECT_EQ(b.act(s), a.act(s));
  bool differs = false;
  for (int i = 0; i < 5; ++i) differs |= a.explore(s) != b.explore(s);
  EXPECT_TRUE(differs);
  DdpgAgent c = a;
  c.reseed_streams(99);
  DdpgAgent d = a;
  d.reseed_streams(99);
  EXPECT_TRUE(c == d);  // a function of the seed alone
}

// With bc_weight > 0 (demonstrations in half the batch, and a critic step large enough that the
// Q filter decides otherwise for some of them after it), the filter uses the updated critic.
void check_update_order(double bc_weight) {
  using Agent = BasicDdpgAgent<double>;
  DdpgConfig cfg = testing::paper_config();
  cfg.tau = 0.05;
  cfg.bc_weight = bc_weight;
  if (bc_weight > 0) cfg.critic_lr = 0.05;
  Agent agent(6, cfg, 11);
  Rng rng(12);
  testing::randomize(agent.actor(), rng, 0.3);
  testing::randomize(agent.critic(), rng, 0.3);
  Batch batch = testing::random_batch(rng, 32, 6);
  if (bc_weight > 0) {
    batch.demos.assign(32, 0);
    for (size_t j = 0; j < 32; j += 2) batch.demos[j] = 1;
  }
  const Agent before = agent;

  Agent probe = before;
  Agent::Vector gc;
  probe.critic_gradient(batch, gc);
  const UpdateStats stats = agent.update(batch);
  EXPECT_EQ(stats.critic_loss, Agent(before).critic_loss(batch));

  auto first_adam_step = [](const Agent::Vector& p, const Agent::Vector& g, double lr) {
    return Agent::Vector(p.array() - lr * g.array() / (g.array().abs() + 1e-8));
  };
  const Agent::Vector critic_expected = first_adam_step(before.critic().flat(), gc, cfg.critic_lr);
  EXPECT_LT((agent.critic().flat() - critic_expected).cwiseAbs().maxCoeff(), 1e-15);

  // the actor gradient is taken with the critic already updated
  probe.critic().flat() = agent.critic().flat();
  if (bc_weight > 0) {
    int flips = 0;
    for (int j = 0; j < 32; j += 2) {
      const std::span<const float> s(batch.states.data() + j * 6, 6);
      const double a = batch.actions[size_t(j)];
      flips += (before.q_value(s, a) > before.q_value(s, before.act(s))) !=
               (probe.q_value(s, a) > probe.q_value(s, probe.act(s)));
    }
    ASSERT_GT(flips, 0) << "the critic step changes no filter decision: the check would be vacuous";
  }
  Agent::Vector ga;
  probe.actor_gradient(batch, ga);
  EXPECT_NEAR(stats.actor_loss, probe.actor_loss(batch), 1e-15);
  const Agent::Vector actor_expected = first_adam_step(before.actor().flat(), ga, cfg.actor_lr);
  EXPECT_LT((agent.actor().flat() - actor_expected).cwiseAbs().maxCoeff(), 1e-15);

  // soft updates with the new online weights
  const Agent::Vector ct =
      cfg.tau * agent.critic().flat() + (1 - cfg.tau) * before.critic_target().flat();
  const Agent::Vector at =
      cfg.tau * agent.actor().flat() + (1 - cfg.tau) * before.actor_target().flat();
  EXPECT_LT((agent.critic_target().flat() - ct).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((agent.actor_target().flat() - at).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(agent.updates(), 1u);
  EXPECT_EQ(agent.critic_optimizer().steps(), 1u);
  EXPECT_EQ(agent.actor_optimizer().steps(), 1u);
}

TEST(DdpgAgent, UpdateIsCriticStepThenActorStepThenSoftUpdates) { check_update_order(0.0); }
TEST(DdpgAgent, CloningFiltersWithTheUpdatedCritic) { check_update_order(5.0); }

// A smaller batch pads its rows; a later full batch must not see anything of it.
TEST(DdpgAgent, BatchesOfDifferentSizesDoNotInterfere) {
  using Agent = BasicDdpgAgent<double>;
  DdpgConfig cfg = testing::paper_config();
  Agent a(6, cfg, 13);
  Rng rng(14);
  testing::randomize(a.actor(), rng, 0.3);
  testing::randomize(a.critic(), rng, 0.3);
  Agent b = a;
  const Batch small = testing::random_batch(rng, 5, 6);
  const Batch full = testing::random_batch(rng, 32, 6);
  Agent::Vector g_small, ga, gb, aa, ab;
  a.critic_gradient(small, g_small);
  a.actor_gradient(small, g_small);
  a.critic_gradient(full, ga);
  b.critic_gradient(full, gb);
  EXPECT_EQ(ga, gb);
  a.actor_gradient(full, aa);
  b.actor_gradient(full, ab);
  EXPECT_EQ(aa, ab);
  EXPECT_EQ(a.update(full), b.update(full));
  EXPECT_TRUE(a == b);
}

// learn() reads its minibatch straight from the replay buffer; it must equal update() on the
// batch that ReplayBuffer::sample() draws with the same engine state.
TEST(DdpgAgent, LearnEqualsUpdateOnTheSampledBatch) {
  DdpgConfig cfg = testing::paper_config();
  DdpgAgent a(6, cfg, 15);
  Rng env(16);
  drive(a, env, 100);
  DdpgAgent b = a;
  // replay the engine: b's replay engine is a's; sample with a copy of it
  const auto stats_a = a.learn();
  ASSERT_TRUE(stats_a.has_value());
  Batch batch;
  Rng replay_engine = b.replay_engine();
  b.replay().sample(replay_engine, cfg.batch_size, batch);
  const UpdateStats stats_b = b.update(batch);
  EXPECT_EQ(*stats_a, stats_b);
  EXPECT_TRUE(weights_equal(a, b));
}

TEST(DdpgAgent, SameSeedSameInputsGiveBitIdenticalAgents) {
  DdpgConfig cfg = testing::paper_config();
  DdpgAgent a(6, cfg, 42), b(6, cfg, 42), c(6, cfg, 43);
  Rng ea(1), eb(1), ec(1);
  drive(a, ea, 300);
  drive(b, eb, 300);
  drive(c, ec, 300);
  EXPECT_EQ(a.updates(), 300u - static_cast<uint64_t>(cfg.batch_size) + 1u);
  EXPECT_TRUE(weights_equal(a, b));
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(a.replay() == b.replay());
  EXPECT_FALSE(weights_equal(a, c));
  EXPECT_FALSE(a.replay() == c.replay());  // different exploration, different transitions
}

// An episode SUMO broke is rolled back: the agent saves what it saved at the mark, and goes on
// as it would have from there. A replay of 64 wraps during the dropped steps.
TEST(DdpgAgent, RollbackReturnsToTheMarkedState) {
  for (const Algorithm algorithm : {Algorithm::kDdpg, Algorithm::kTd3}) {
    SCOPED_TRACE(int(algorithm));
    DdpgConfig cfg = testing::paper_config();
    cfg.algorithm = algorithm;
    cfg.replay_capacity = 64;
    DdpgAgent a(6, cfg, 42);
    Rng env(1);
    drive(a, env, 100);
    DdpgAgent at_mark = a;
    a.mark();
    Rng dropped = env;
    drive(a, dropped, 150);
    ASSERT_FALSE(a == at_mark);
    a.rollback();
    EXPECT_TRUE(a == at_mark);
    BinaryWriter wa, wm;
    a.save(wa);
    at_mark.save(wm);
    EXPECT_EQ(wa.bytes(), wm.bytes());
    Rng env_a = env, env_m = env;
    drive(a, env_a, 80);
    drive(at_mark, env_m, 80);
    EXPECT_TRUE(a == at_mark);
  }
}

TEST(DdpgAgent, BadConfigIsAConfigError) {
  DdpgConfig cfg = testing::paper_config();
  cfg.a_min = 4.0;
  EXPECT_THROW(DdpgAgent(6, cfg, 1), ConfigError);
  DdpgConfig cfg2 = testing::paper_config();
  cfg2.hidden = {};
  EXPECT_THROW(DdpgAgent(6, cfg2, 1), ConfigError);
  DdpgConfig cfg3 = testing::paper_config();
  cfg3.replay_capacity = 8;
  EXPECT_THROW(DdpgAgent(6, cfg3, 1), ConfigError);
}

// ---------------------------------------------------------------------------------------------
// checkpoints of an agent

class DdpgAgentCheckpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rampmerge_agent_ckpt_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // A checkpoint as the trainer writes it: two agents and a section of its own.
  fs::path write(const DdpgAgent& merge, const DdpgAgent& traffic) {
    CheckpointFile f;
    BinaryWriter m, t, trainer;
    merge.save(m);
    traffic.save(t);
    trainer.write_u64(123456);
    f.add_section("merge_agent", std::move(m));
    f.add_section("traffic_agent", std::move(t));
    f.add_section("trainer", std::move(trainer));
    const fs::path path = dir_ / "ckpt_000025000.ckpt";
    f.write(path);
    return path;
  }

  fs::path dir_;
};

// Expects CheckpointError naming the file, with every part in the message.
template <class F>
void expect_refused(F&& f, const fs::path& file, const std::vector<std::string>& parts = {}) {
  try {
    f();
    ADD_FAILURE() << "no CheckpointError";
  } catch (const CheckpointError& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, ::testing::HasSubstr(file.string())) << msg;
    for (const auto& p : parts)
      EXPECT_THAT(msg, ::testing::HasSubstr(p)) << "'" << p << "' not in: " << msg;
  }
}

TEST_F(DdpgAgentCheckpoint, RoundTripIsBitExactAndContinuesIdentically) {
  DdpgConfig cfg = testing::paper_config();
  DdpgAgent merge(6, cfg, 1), traffic(5, cfg, 2);
  Rng env(3);
  drive(merge, env, 200);
  drive(traffic, env, 100);
  const fs::path path = write(merge, traffic);

  // agents built with other seeds take over the whole state
  DdpgAgent merge2(6, cfg, 99), traffic2(5, cfg, 98);
  const CheckpointFile f = CheckpointFile::read(path);
  BinaryReader rm = f.section("merge_agent");
  merge2.load(rm);
  BinaryReader rt = f.section("traffic_agent");
  traffic2.load(rt);
  EXPECT_EQ(f.section("trainer").read_u64("steps"), 123456u);
  EXPECT_TRUE(merge2 == merge);
  EXPECT_TRUE(traffic2 == traffic);

  // continuing after the reload equals continuing without it
  Rng e1(4), e2(4);
  drive(merge, e1, 150);
  drive(merge2, e2, 150);
  EXPECT_TRUE(merge2 == merge);
  EXPECT_EQ(merge2.sigma(), merge.sigma());
}

TEST_F(DdpgAgentCheckpoint, RestoreRebuildsAnAgentFromItsSectionAlone) {
  DdpgConfig cfg = testing::paper_config();
  cfg.hidden = {20, 10};
  cfg.replay_capacity = 300;
  cfg.gamma = 0.95;
  DdpgAgent merge(7, cfg, 1), traffic(8, testing::paper_config(), 2);
  Rng env(3);
  drive(merge, env, 80);
  const fs::path path = write(merge, traffic);
  const CheckpointFile f = CheckpointFile::read(path);
  BinaryReader r = f.section("merge_agent");
  const DdpgAgent back = DdpgAgent::restore(r);
  EXPECT_EQ(back.state_dim(), 7);
  EXPECT_EQ(back.config(), cfg);
  EXPECT_TRUE(back == merge);
  BinaryReader t = f.section("trainer");
  expect_refused([&] { DdpgAgent::restore(t); }, path, {"section 'trainer'", "agent tag"});
  BinaryReader d = f.section("traffic_agent");
  expect_refused([&] { BasicDdpgAgent<double>::restore(d); }, path, {"scalars"});
}

// The bytes of an agent's section as format 3, 4, 5 or 6 wrote them: format 7's action_margin
// (after bc_filter) removed; for 5 and below also format 6's bc_filter (after bc_weight); for 4
// and 3 also format 5's bc_weight (after n_step) and the replay's demonstration flags (its last
// array); for 3 n_step too.
std::string older_format(const DdpgAgent& agent, uint32_t to) {
  BinaryWriter w;
  agent.save(w);
  std::string v = w.bytes();
  BinaryWriter rw;
  agent.replay().save(rw);
  const std::string replay = rw.bytes();
  const size_t replay_at = v.find(replay);
  EXPECT_NE(replay_at, std::string::npos);
  EXPECT_EQ(v.find(replay, replay_at + 1), std::string::npos) << "the replay's bytes are unique";
  const size_t flags = 8 + size_t(agent.replay().size());  // u64 count, then one byte each
  if (to < 5) v.erase(replay_at + replay.size() - flags, flags);

  uint64_t tag_len = 0;
  std::memcpy(&tag_len, v.data(), 8);
  const size_t format_at = 8 + tag_len;
  uint32_t format = 0;
  std::memcpy(&format, v.data() + format_at, 4);
  EXPECT_EQ(format, 7u);
  std::memcpy(v.data() + format_at, &to, 4);
  const size_t hidden_at = format_at + 4 + 4 + 4;  // format, scalar size, state_dim
  uint32_t layers = 0;
  std::memcpy(&layers, v.data() + hidden_at, 4);
  // capacity, batch, 13 doubles, the critic-input flag, penalty, algorithm, 2 noises, delay, floor
  const size_t n_step_at = hidden_at + 4 + 4 * layers + 4 + 4 + 13 * 8 + 1 + 8 + 4 + 16 + 4 + 8;
  int32_t stored = 0;
  std::memcpy(&stored, v.data() + n_step_at, 4);
  EXPECT_EQ(stored, agent.config().n_step);
  double bc = 0.0;
  std::memcpy(&bc, v.data() + n_step_at + 4, 8);
  EXPECT_EQ(bc, agent.config().bc_weight);
  uint32_t filter = 9;
  std::memcpy(&filter, v.data() + n_step_at + 12, 4);
  EXPECT_EQ(filter, static_cast<uint32_t>(agent.config().bc_filter));
  double margin = -1.0;
  std::memcpy(&margin, v.data() + n_step_at + 16, 8);
  EXPECT_EQ(margin, agent.config().action_margin);
  v.erase(n_step_at + 16, 8);
  if (to < 6) v.erase(n_step_at + 12, 4);
  if (to < 5) v.erase(n_step_at + 4, 8);
  if (to < 4) v.erase(n_step_at, 4);
  return v;
}

// Format 4 stores n_step; a format-3 section (the same bytes without it) restores with n_step 1.
TEST_F(DdpgAgentCheckpoint, NStepRoundTripsAndFormat3ReadsItAsOne) {
  DdpgConfig cfg = testing::paper_config();
  cfg.n_step = 5;
  DdpgAgent agent(6, cfg, 1);
  BinaryWriter w;
  agent.save(w);
  BinaryReader r7(w.bytes(), "format 7");
  EXPECT_EQ(DdpgAgent::restore(r7).config().n_step, 5);

  const std::string v3 = older_format(agent, 3);
  BinaryReader r3(v3, "format 3");
  const DdpgAgent back = DdpgAgent::restore(r3);
  EXPECT_EQ(back.config().n_step, 1);
  DdpgConfig expect = cfg;
  expect.n_step = 1;
  EXPECT_EQ(back.config(), expect);
}

// Format 5 stores bc_weight and which replayed transitions are demonstrations, format 6 bc_filter;
// a format-5 section restores with the q filter, a format-4 one with cloning off and no
// demonstration, every other transition as it was.
TEST_F(DdpgAgentCheckpoint, DemonstrationFlagsRoundTripAndFormat4ReadsNone) {
  DdpgConfig cfg = testing::paper_config();
  cfg.bc_weight = 0.25;
  cfg.bc_filter = config::BcFilter::kReturn;
  DdpgAgent agent(6, cfg, 1);
  Rng rng(2);
  for (int t = 0; t < 40; ++t) {
    agent.remember(random_state(rng, 6), 0.1 * t - 2.0, -1.0, random_state(rng, 6), t % 7 == 6,
                   1 + t % 3, t % 4 == 1);
  }
  BinaryWriter w;
  agent.save(w);
  BinaryReader r7(w.bytes(), "format 7");
  const DdpgAgent back = DdpgAgent::restore(r7);
  EXPECT_TRUE(back == agent);
  EXPECT_EQ(back.config().bc_weight, 0.25);
  EXPECT_EQ(back.config().bc_filter, config::BcFilter::kReturn);
  int demos = 0;
  for (int k = 0; k < back.replay().size(); ++k) {
    EXPECT_EQ(back.replay().demo(k), k % 4 == 1) << "slot " << k;
    demos += back.replay().demo(k);
  }
  EXPECT_EQ(demos, 10);

  const std::string v5 = older_format(agent, 5);
  BinaryReader r5(v5, "format 5");
  const DdpgAgent five = DdpgAgent::restore(r5);
  EXPECT_EQ(five.config().bc_weight, 0.25);
  EXPECT_EQ(five.config().bc_filter, config::BcFilter::kQ);
  EXPECT_TRUE(five.replay() == agent.replay());

  const std::string v4 = older_format(agent, 4);
  BinaryReader r4(v4, "format 4");
  const DdpgAgent old = DdpgAgent::restore(r4);
  EXPECT_EQ(old.config().bc_weight, 0.0);
  ASSERT_EQ(old.replay().size(), 40);
  for (int k = 0; k < 40; ++k) {
    EXPECT_FALSE(old.replay().demo(k));
    EXPECT_EQ(old.replay().action(k), agent.replay().action(k));
    EXPECT_EQ(old.replay().steps(k), agent.replay().steps(k));
  }
}

// Format 7 stores action_margin; a format-6 section (the same bytes without it) restores with the
// margin off, every other field as it was.
TEST_F(DdpgAgentCheckpoint, ActionMarginRoundTripsAndFormat6ReadsItAsZero) {
  DdpgConfig cfg = testing::paper_config();
  cfg.action_margin = 0.125;
  DdpgAgent agent(6, cfg, 1);
  BinaryWriter w;
  agent.save(w);
  BinaryReader r7(w.bytes(), "format 7");
  const DdpgAgent back = DdpgAgent::restore(r7);
  EXPECT_TRUE(back == agent);
  EXPECT_EQ(back.config().action_margin, 0.125);

  const std::string v6 = older_format(agent, 6);
  BinaryReader r6(v6, "format 6");
  DdpgConfig expect = cfg;
  expect.action_margin = 0.0;
  EXPECT_EQ(DdpgAgent::restore(r6).config(), expect);
}

// Format 2 added the saturation penalty after the critic-input flag; a format-1 section (every
// checkpoint written before it) still restores, with the penalty off. The format-1 bytes are
// the format-2 fixture (tests/agent/data, written by the build before TD3) without the penalty.
TEST_F(DdpgAgentCheckpoint, SaturationPenaltyRoundTripsAndFormat1StillReads) {
  DdpgConfig cfg = testing::paper_config();
  cfg.actor_saturation_penalty = 0.5;
  DdpgAgent with(6, cfg, 1);
  BinaryWriter w;
  with.save(w);
  const std::string current = w.bytes();
  BinaryReader rc(current, "current format");
  EXPECT_EQ(DdpgAgent::restore(rc).config().actor_saturation_penalty, 0.5);

  std::ifstream in(std::string(RAMPMERGE_SOURCE_DIR) + "/tests/agent/data/ddpg_format2.agent",
                   std::ios::binary);
  const std::string v2((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  BinaryReader r2(v2, "format 2");
  const DdpgAgent two = DdpgAgent::restore(r2);
  ASSERT_EQ(two.config().actor_saturation_penalty, 0.25);
  std::string v1 = v2;
  uint64_t tag_len = 0;
  std::memcpy(&tag_len, v1.data(), 8);
  const size_t format_at = 8 + tag_len;
  uint32_t format = 0;
  std::memcpy(&format, v1.data() + format_at, 4);
  ASSERT_EQ(format, 2u);
  const uint32_t one = 1;
  std::memcpy(v1.data() + format_at, &one, 4);
  const size_t hidden_at = format_at + 4 + 4 + 4;  // format, scalar size, state_dim
  uint32_t layers = 0;
  std::memcpy(&layers, v1.data() + hidden_at, 4);
  const size_t penalty_at = hidden_at + 4 + 4 * layers + 4 + 4 + 13 * 8 + 1;
  double stored = -1.0;
  std::memcpy(&stored, v1.data() + penalty_at, 8);
  ASSERT_EQ(stored, 0.25) << "the penalty is not where format 2 puts it";
  v1.erase(penalty_at, 8);
  BinaryReader r1(v1, "format 1");
  const DdpgAgent old = DdpgAgent::restore(r1);
  EXPECT_EQ(old.config().actor_saturation_penalty, 0.0);
  EXPECT_TRUE(weights_equal(old, two));
  EXPECT_TRUE(old.replay() == two.replay());
  EXPECT_EQ(old.updates(), two.updates());
}

TEST_F(DdpgAgentCheckpoint, TruncatedFilesAreRefused) {
  DdpgConfig cfg = testing::paper_config();
  cfg.replay_capacity = 200;
  DdpgAgent merge(6, cfg, 1), traffic(5, cfg, 2);
  Rng env(3);
  drive(merge, env, 60);
  const fs::path path = write(merge, traffic);
  const std::string bytes = read_file(path);
  for (size_t n : {size_t{0}, size_t{5}, size_t{30}, bytes.size() / 3, bytes.size() / 2,
                   bytes.size() - 4, bytes.size() - 1}) {
    write_file_atomic(path, bytes.substr(0, n));
    expect_refused([&] { CheckpointFile::read(path); }, path);
  }
}

TEST_F(DdpgAgentCheckpoint, AnyFlippedByteIsRefusedAndLeavesTheAgentUnchanged) {
  DdpgConfig cfg = testing::paper_config();
  cfg.replay_capacity = 100;
  DdpgAgent merge(6, cfg, 1), traffic(5, cfg, 2);
  Rng env(3);
  drive(merge, env, 60);
  const fs::path path = write(merge, traffic);
  const std::string bytes = read_file(path);
  Rng pick(5);
  for (int k = 0; k < 300; ++k) {
    // the header and the last bytes always, elsewhere at random
    const size_t i = k < 40   ? static_cast<size_t>(k)
                     : k < 44 ? bytes.size() - static_cast<size_t>(k - 39)
                              : static_cast<size_t>(uniform_index(pick, bytes.size()));
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ (1 << (k % 8)));
    write_file_atomic(path, bad);
    expect_refused([&] { CheckpointFile::read(path); }, path);
  }
}

TEST_F(DdpgAgentCheckpoint, WrongShapesAreRefusedAndLeaveTheAgentUnchanged) {
  DdpgConfig cfg = testing::paper_config();
  cfg.replay_capacity = 100;
  DdpgAgent merge(6, cfg, 1), traffic(5, cfg, 2);
  Rng env(3);
  drive(merge, env, 40);
  const fs::path path = write(merge, traffic);
  const CheckpointFile f = CheckpointFile::read(path);

  // a traffic agent (state 5) given the merge section (state 6)
  DdpgAgent other(5, cfg, 7);
  const DdpgAgent before = other;
  expect_refused(
      [&] {
        BinaryReader r = f.section("merge_agent");
        other.load(r);
      },
      path, {"merge_agent", "wrong shape", "state_dim"});
  EXPECT_TRUE(other == before);

  DdpgConfig wide = cfg;
  wide.hidden = {64, 64};
  DdpgAgent w(6, wide, 7);
  expect_refused(
      [&] {
        BinaryReader r = f.section("merge_agent");
        w.load(r);
      },
      path, {"wrong shape", "hidden widths 30,30", "64,64"});

  DdpgConfig bigger = cfg;
  bigger.replay_capacity = 1000;
  DdpgAgent b(6, bigger, 7);
  expect_refused(
      [&] {
        BinaryReader r = f.section("merge_agent");
        b.load(r);
      },
      path, {"replay capacity"});

  BasicDdpgAgent<double> d(6, cfg, 7);
  expect_refused(
      [&] {
        BinaryReader r = f.section("merge_agent");
        d.load(r);
      },
      path, {"scalars"});

  DdpgConfig range = cfg;
  range.a_max = 3.0;
  DdpgAgent ra(6, range, 7);
  expect_refused(
      [&] {
        BinaryReader r = f.section("merge_agent");
        ra.load(r);
      },
      path, {"action range"});

  // a section that is not an agent
  DdpgAgent m(6, cfg, 7);
  expect_refused(
      [&] {
        BinaryReader r = f.section("trainer");
        m.load(r);
      },
      path, {"trainer"});
}

}  // namespace
}  // namespace rampmerge::agent
