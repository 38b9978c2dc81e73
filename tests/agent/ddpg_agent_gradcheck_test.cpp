// The DDPG losses' gradients against central finite differences, in double (label: gradcheck).
// The critic gradient comes from the TD loss; the actor gradient flows through the critic's
// action input and the tanh mapping.

#include <gtest/gtest.h>

#include <vector>

#include "agent/ddpg_agent.hpp"
#include "agent_test_util.hpp"

namespace rampmerge::agent {
namespace {

using Agent = BasicDdpgAgent<double>;
using testing::rel_error;

constexpr double kStep = 1e-5;
constexpr double kTolerance = 1e-5;

// An agent whose four networks are no longer copies of each other, with weights large enough for
// gradients well above rounding.
Agent make_agent(int state_dim, Rng& rng, bool normalized_action, double saturation_penalty,
                 Algorithm algorithm, double bc_weight, config::BcFilter bc_filter,
                 double action_margin) {
  DdpgConfig cfg = testing::paper_config();
  cfg.action_margin = action_margin;
  cfg.bc_weight = bc_weight;
  cfg.bc_filter = bc_filter;
  cfg.algorithm = algorithm;
  cfg.critic_normalized_action = normalized_action;
  cfg.actor_saturation_penalty = saturation_penalty;
  cfg.tau = 0.3;
  cfg.policy_delay = 1;  // every update moves every network, so that all of them differ
  Agent agent(state_dim, cfg, 5);
  for (int i = 0; i < 3; ++i) {
    testing::randomize(agent.actor(), rng, 0.4);
    testing::randomize(agent.critic(), rng, 0.4);
    if (agent.td3()) testing::randomize(agent.critic2(), rng, 0.4);
    agent.update(testing::random_batch(rng, cfg.batch_size, state_dim));
  }
  return agent;
}

enum class Which { kCritic, kCritic2, kActor };

void check(Which which, bool normalized_action, double saturation_penalty = 0.0,
           Algorithm algorithm = Algorithm::kDdpg, double bc_weight = 0.0,
           config::BcFilter bc_filter = config::BcFilter::kQ, double action_margin = 0.0) {
  Rng rng(derive_seed(3, which == Which::kActor ? "actor" : "critic"));
  const int state_dim = 6;
  Agent agent = make_agent(state_dim, rng, normalized_action, saturation_penalty, algorithm,
                           bc_weight, bc_filter, action_margin);
  const int critic = which == Which::kCritic2 ? 1 : 0;
  // rewards of order 1 after scaling keep the loss, and so its rounding, small
  Batch batch = testing::random_batch(rng, 32, state_dim, false);
  if (action_margin > 0) {
    // the margin's clip holds some samples at a limit (no gradient) and leaves others inside
    int clipped = 0;
    for (int j = 0; j < 32; ++j) {
      const std::span<const float> s(batch.states.data() + j * state_dim, size_t(state_dim));
      const double a = agent.act(s);
      clipped += a == agent.config().a_min || a == agent.config().a_max;
    }
    EXPECT_GT(clipped, 0);
    EXPECT_LT(clipped, 24);
  }
  for (double& r : batch.rewards) r = uniform(rng, -1000.0, 1000.0);
  // every other sample a demonstration (behaviour cloning, when bc_weight > 0)
  batch.demos.assign(32, 0);
  for (size_t j = 0; j < 32; j += 2) batch.demos[j] = 1;
  if (bc_weight > 0) {
    // the filter keeps some demonstrations and drops others, or the check would be vacuous
    const std::vector<double> y = agent.targets(batch, std::vector<double>(32, 0.0));
    int kept = 0;
    for (int j = 0; j < 32; j += 2) {
      const std::span<const float> s(batch.states.data() + j * state_dim, size_t(state_dim));
      const double mu = agent.q_value(s, agent.act(s));
      const double ref = bc_filter == config::BcFilter::kQ
                             ? agent.q_value(s, batch.actions[size_t(j)])
                             : y[size_t(j)];
      kept += ref > mu;
    }
    EXPECT_GT(kept, 0);
    EXPECT_LT(kept, 16);
  }

  Agent::Net& net =
      which == Which::kActor ? agent.actor() : (critic == 1 ? agent.critic2() : agent.critic());
  auto loss = [&] {
    return which == Which::kActor ? agent.actor_loss(batch) : agent.critic_loss(batch, critic);
  };
  Agent::Vector grad;
  if (which != Which::kActor) {
    agent.critic_gradient(batch, grad, critic);
  } else {
    agent.actor_gradient(batch, grad);
  }
  const std::vector<double> g = testing::logical(net, grad);
  std::vector<double> p = testing::logical(net, net.flat());

  int bad = 0;
  int zero = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    std::vector<double> q = p;
    q[k] = p[k] + kStep;
    net.unpack(q, net.flat());
    const double lp = loss();
    q[k] = p[k] - kStep;
    net.unpack(q, net.flat());
    const double lm = loss();
    const double numeric = (lp - lm) / (2.0 * kStep);
    if (numeric == 0.0 && g[k] == 0.0) ++zero;
    if (rel_error(g[k], numeric) >= kTolerance) {
      ++bad;
      ADD_FAILURE() << "parameter " << k << ": backprop " << g[k] << ", numeric " << numeric;
      if (bad > 10) break;
    }
  }
  net.unpack(p, net.flat());
  EXPECT_LT(zero, static_cast<int>(p.size()) / 2)
      << "most gradients are zero: the check would be vacuous";
}

TEST(DdpgGradcheck, CriticGradientMatchesTdLoss) { check(Which::kCritic, true); }
TEST(DdpgGradcheck, ActorGradientFollowsTheCriticsActionGradient) { check(Which::kActor, true); }
TEST(DdpgGradcheck, ActorGradientWithTheActionInPaperUnits) { check(Which::kActor, false); }
// lambda large enough that the log-cosh term is a sizeable share of the loss
TEST(DdpgGradcheck, ActorGradientWithTheSaturationPenalty) { check(Which::kActor, true, 2.0); }
// behaviour cloning on the demonstrations the Q filter passes, weighted to be a sizeable share
TEST(DdpgGradcheck, ActorGradientWithBehaviourCloning) {
  check(Which::kActor, true, 0.0, Algorithm::kDdpg, 5.0);
}
TEST(DdpgGradcheck, ActorGradientWithBehaviourCloningByTheReturnFilter) {
  check(Which::kActor, true, 0.0, Algorithm::kDdpg, 5.0, config::BcFilter::kReturn);
}
// the action margin: the gain inside the range, no gradient where its clip holds the action
TEST(DdpgGradcheck, ActorGradientThroughTheActionMargin) {
  check(Which::kActor, true, 0.0, Algorithm::kDdpg, 0.0, config::BcFilter::kQ, 1.0);
}
TEST(Td3Gradcheck, ActorGradientThroughTheMarginWithCloningAndPenalty) {
  check(Which::kActor, false, 2.0, Algorithm::kTd3, 5.0, config::BcFilter::kQ, 0.6);
}
TEST(Td3Gradcheck, ActorGradientWithBehaviourCloningInPaperUnits) {
  check(Which::kActor, false, 2.0, Algorithm::kTd3, 5.0);
}
// TD3: each twin regresses on the clipped double-Q target; the actor follows the first critic
TEST(Td3Gradcheck, FirstCriticGradientMatchesItsTdLoss) {
  check(Which::kCritic, true, 0.0, Algorithm::kTd3);
}
TEST(Td3Gradcheck, SecondCriticGradientMatchesItsTdLoss) {
  check(Which::kCritic2, true, 0.0, Algorithm::kTd3);
}
TEST(Td3Gradcheck, ActorGradientFollowsTheFirstCritic) {
  check(Which::kActor, true, 0.0, Algorithm::kTd3);
}
TEST(Td3Gradcheck, ActorGradientWithThePenaltyInPaperUnits) {
  check(Which::kActor, false, 2.0, Algorithm::kTd3);
}

}  // namespace
}  // namespace rampmerge::agent
