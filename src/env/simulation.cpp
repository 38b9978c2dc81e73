#include "env/simulation.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::env {

SimulationTally simulate(MergeEnv& env, const config::Config& config,
                         const Controllers& controllers, int64_t episodes,
                         const std::function<StepObserver*(int64_t, uint64_t)>& hook,
                         const std::function<void(const SimulationTally&)>& on_episode) {
  SimulationTally t;
  EpisodeRunner runner;
  for (int64_t i = 0; i < episodes; ++i) {
    Rng draw(derive_seed(config.seed, "simulate/scenario", uint64_t(i)));
    const auto scenario = scenario::sample_training_scenario(config, draw);
    const uint64_t seed = derive_seed(config.seed, "simulate/episode", uint64_t(i));
    StepObserver* observer = hook ? hook(i, seed) : nullptr;
    EpisodeStats st;
    try {
      st = runner.run(env, scenario, seed, controllers, observer);
    } catch (const SumoError& e) {
      throw SumoError("simulate episode " + std::to_string(i + 1) + " of " +
                      std::to_string(episodes) + ": " + e.what());
    }
    ++t.outcomes[static_cast<size_t>(st.outcome)];
    ++t.episodes;
    t.steps += st.steps;
    t.ego_return += st.ego_return;
    if (on_episode) on_episode(t);
  }
  return t;
}

}  // namespace rampmerge::env
