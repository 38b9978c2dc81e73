#pragma once

// Helpers shared by the agent tests: random batches, random parameters, finite differences.

#include <cmath>
#include <vector>

#include "agent/ddpg_agent.hpp"
#include "agent/mlp.hpp"
#include "agent/replay_buffer.hpp"
#include "core/rng.hpp"

namespace rampmerge::agent::testing {

// The paper's DDPG (docs/model.md §7): the learner defaults with the project's departures (a larger
// replay, the saturation penalty) set back, as the agent's tests and benchmarks assume.
inline DdpgConfig paper_config() {
  DdpgConfig cfg;
  cfg.replay_capacity = 10000;
  cfg.actor_saturation_penalty = 0.0;
  cfg.n_step = 1;
  return cfg;
}

// A batch of n random transitions: states in [-1, 1], actions in [a_min, a_max], rewards -|a|
// plus (if paper_terms) the paper's terminal terms on every third, every fifth one terminal.
inline Batch random_batch(Rng& rng, int n, int state_dim, bool paper_terms = true,
                          double a_min = -5.0, double a_max = 4.0) {
  Batch b;
  b.resize(n, state_dim);
  for (auto& s : b.states) s = static_cast<float>(uniform(rng, -1.0, 1.0));
  for (auto& s : b.next_states) s = static_cast<float>(uniform(rng, -1.0, 1.0));
  const double terms[] = {1e3, -1e5, -1e6, 0.0};
  for (int j = 0; j < n; ++j) {
    b.actions[j] = uniform(rng, a_min, a_max);
    b.rewards[j] =
        -std::abs(b.actions[j]) + (paper_terms && j % 3 == 0 ? terms[uniform_index(rng, 4)] : 0.0);
    b.dones[j] = j % 5 == 4 ? 1 : 0;
  }
  return b;
}

// Sets every logical parameter of net to U[-bound, bound].
template <class S>
void randomize(Mlp<S>& net, Rng& rng, double bound) {
  std::vector<S> values(static_cast<size_t>(net.num_parameters()));
  for (auto& v : values) v = static_cast<S>(uniform(rng, -bound, bound));
  net.unpack(values, net.flat());
}

// The logical parameters of a flat()-layout vector.
template <class S>
std::vector<S> logical(const Mlp<S>& net, const typename Mlp<S>::Vector& padded) {
  std::vector<S> out(static_cast<size_t>(net.num_parameters()));
  net.pack(padded, out);
  return out;
}

// |a - n| / max(|a|, |n|, floor): relative error, absolute below the floor.
inline double rel_error(double a, double n, double floor = 1e-4) {
  return std::abs(a - n) / std::max({std::abs(a), std::abs(n), floor});
}

}  // namespace rampmerge::agent::testing
