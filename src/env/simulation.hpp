#pragma once

#include <array>
#include <cstdint>
#include <functional>

#include "config/config.hpp"
#include "env/runner.hpp"

namespace rampmerge::env {

// What a batch of episodes came to.
struct SimulationTally {
  std::array<int64_t, 5> outcomes{};  // indexed by reward::Outcome
  int64_t episodes = 0;
  int64_t steps = 0;
  double ego_return = 0.0;  // summed, paper units

  int64_t count(Outcome o) const { return outcomes[static_cast<size_t>(o)]; }
  double mean_ego_return() const { return episodes ? ego_return / double(episodes) : 0.0; }
};

// Runs `episodes` episodes with fixed controllers on scenarios sampled as in training (episode i
// draws its scenario from derive_seed(seed, "simulate/scenario", i) and is reset with
// derive_seed(seed, "simulate/episode", i)). `hook` may return an observer for episode i (given
// its seed); `on_episode` sees the tally after each. Throws: ConfigError, SumoError.
SimulationTally simulate(MergeEnv& env, const config::Config& config,
                         const Controllers& controllers, int64_t episodes,
                         const std::function<StepObserver*(int64_t, uint64_t)>& hook = {},
                         const std::function<void(const SimulationTally&)>& on_episode = {});

}  // namespace rampmerge::env
