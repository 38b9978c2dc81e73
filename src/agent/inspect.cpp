#include "agent/inspect.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "agent/replay_buffer.hpp"

namespace rampmerge::agent {

namespace {

// total / n: a share or a mean, 0 over an empty set
double per(double total, int64_t n) { return n > 0 ? total / static_cast<double>(n) : 0.0; }

}  // namespace

Inspection inspect(DdpgAgent& agent, const InspectOptions& options) {
  const DdpgConfig& cfg = agent.config();
  const ReplayBuffer& replay = agent.replay();
  const double mid = (cfg.a_max + cfg.a_min) / 2;
  const double half = (cfg.a_max - cfg.a_min) / 2;

  Inspection out;
  out.transitions = replay.size();
  out.updates = agent.updates();
  out.sigma_mps2 = agent.sigma();

  int64_t coast = 0, demo_coast = 0, at_min = 0, at_max = 0, q_pass = 0, return_pass = 0;
  double abs_a = 0, demo_abs_a = 0, gap = 0, demo_gap = 0;
  std::vector<double> dq;
  dq.reserve(static_cast<size_t>(replay.size()));
  std::vector<int> demos;
  std::vector<double> q_mu_of_demo;
  for (int slot = 0; slot < replay.size(); ++slot) {
    const auto s = replay.state(slot);
    const double a = replay.action(slot);
    const double mu = agent.act(s);
    const bool coasting = std::abs(a) <= options.coast_mps2;
    const double gap_u = std::abs(mu - a) / half;
    coast += coasting;
    abs_a += std::abs(a);
    gap += gap_u;
    at_min += (mu - mid) / half <= -options.limit_u;
    at_max += (mu - mid) / half >= options.limit_u;
    // the critic's pull on the actor: a central difference around mu(s) inside the range
    const double lo = std::max(cfg.a_min, mu - options.dq_step_mps2);
    const double hi = std::min(cfg.a_max, mu + options.dq_step_mps2);
    if (hi > lo)
      dq.push_back(std::abs(agent.q_value(s, hi) - agent.q_value(s, lo)) / (hi - lo) * half);
    if (replay.demo(slot)) {
      const double q_mu = agent.q_value(s, mu);
      demos.push_back(slot);
      q_mu_of_demo.push_back(q_mu);
      demo_coast += coasting;
      demo_abs_a += std::abs(a);
      demo_gap += gap_u;
      q_pass += agent.q_value(s, a) > q_mu;
    }
  }
  // the return filter's y: the critic targets, a batch at a time (no target-policy noise)
  Batch batch;
  const std::vector<double> no_noise(static_cast<size_t>(cfg.batch_size), 0.0);
  for (size_t begin = 0; begin < demos.size(); begin += static_cast<size_t>(cfg.batch_size)) {
    const size_t n = std::min(demos.size() - begin, static_cast<size_t>(cfg.batch_size));
    replay.gather(std::span<const int>(demos.data() + begin, n), batch);
    const auto y = agent.targets(batch, std::span<const double>(no_noise.data(), n));
    for (size_t j = 0; j < n; ++j) return_pass += y[j] > q_mu_of_demo[begin + j];
  }

  const int64_t all = replay.size();
  const auto n_demos = static_cast<int64_t>(demos.size());
  out.demonstrations = n_demos;
  out.coast_share = per(double(coast), all);
  out.demo_coast_share = per(double(demo_coast), n_demos);
  out.mean_abs_action_mps2 = per(abs_a, all);
  out.demo_mean_abs_action_mps2 = per(demo_abs_a, n_demos);
  out.mean_actor_gap_u = per(gap, all);
  out.demo_mean_actor_gap_u = per(demo_gap, n_demos);
  out.q_filter_pass = per(double(q_pass), n_demos);
  out.return_filter_pass = per(double(return_pass), n_demos);
  out.actor_at_min_share = per(double(at_min), all);
  out.actor_at_max_share = per(double(at_max), all);
  if (!dq.empty()) {
    double sum = 0;
    for (double v : dq) sum += v;
    out.mean_abs_dq_du = per(sum, static_cast<int64_t>(dq.size()));
    // the median; of an even count, the mean of the two middle values
    const auto mid_it = dq.begin() + static_cast<std::ptrdiff_t>(dq.size() / 2);
    std::nth_element(dq.begin(), mid_it, dq.end());
    out.median_abs_dq_du = *mid_it;
    if (dq.size() % 2 == 0) {
      out.median_abs_dq_du = (out.median_abs_dq_du + *std::max_element(dq.begin(), mid_it)) / 2;
    }
  }
  return out;
}

}  // namespace rampmerge::agent
