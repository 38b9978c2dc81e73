#include "env/runner.hpp"

#include "core/error.hpp"
#include "core/format.hpp"

namespace rampmerge::env {

using scenario::Role;

EpisodeStats EpisodeRunner::run(MergeEnv& env, const scenario::Scenario& scenario, uint64_t seed,
                                const Controllers& c, StepObserver* observer) {
  try {
    return run_episode(env, scenario, seed, c, observer);
  } catch (const SumoError& e) {
    throw SumoError("episode of cell ramp " + format::brief(scenario.ramp_length_m) +
                    " m, differential " + format::brief(scenario.differential_m) + " m, gap " +
                    format::brief(scenario.gap_m) + " m, seed " + std::to_string(seed) + ": " +
                    e.what());
  }
}

EpisodeStats EpisodeRunner::run_episode(MergeEnv& env, const scenario::Scenario& scenario,
                                        uint64_t seed, const Controllers& c,
                                        StepObserver* observer) {
  if (c.merge == nullptr) throw ConfigError("no controller for the merge vehicles");
  for (const auto& v : scenario.vehicles) {
    if (v.role == Role::kTraffic && !scenario::sumo_driven(v) &&
        c.for_traffic(v.policy) == nullptr) {
      throw ConfigError("traffic policy '" + std::string(config::to_string(v.policy)) +
                        "' has no controller (reactive traffic needs a trained traffic network)");
    }
  }
  env.reset(scenario, seed);
  if (observer) observer->on_reset(env);

  EpisodeStats st;
  const safety::RssParams rss = safety::rss_params(env.config().safety);
  const double dt = env.config().scene.limits.dt_s;
  while (!env.done()) {
    // every present vehicle picks its acceleration from what it sees
    accel_.assign(size_t(env.num_slots()), 0.0);
    for (const auto& v : env.snapshot().vehicles) {
      const auto& spec = env.spec(v.slot);
      if (scenario::sumo_driven(spec)) continue;  // SUMO's driver acts by itself
      policy::Policy* p = scenario::is_merge(v.role) ? c.merge : c.for_traffic(spec.policy);
      if (p == nullptr) {
        throw ConfigError("traffic policy '" + std::string(config::to_string(spec.policy)) +
                          "' has no controller");
      }
      const auto obs = env.observe(v);
      Rng& rng = scenario::is_merge(v.role) ? env.merge_rng() : env.rng();
      accel_[size_t(v.slot)] = p->act({obs, env.snapshot(), v, spec, env.steps()}, rng);
    }
    const bool post = env.in_post_merge();  // this step is in the post-merge horizon
    env.step(accel_);
    if (observer) observer->on_step(env, accel_);
    if (safety_) safety::observe_ego(env.snapshot(), MergeEnv::kEgoSlot, dt, rss, st.safety);
    if (post) continue;  // the paper's tallies end at the merge

    // the step that decides the outcome
    if (env.outcome() != Outcome::kRunning) {
      st.outcome = env.outcome();
      st.steps = env.steps();
      st.front_merged = env.front_merged();
      st.front_collision =
          st.outcome == Outcome::kCollision && !env.events().collided(MergeEnv::kEgoSlot);
    }

    // tally the step
    for (const auto& v : env.previous().vehicles) {
      const double r = env.reward(v.slot).total();
      const Role role = env.spec(v.slot).role;
      if (role == Role::kEgo) {
        st.ego_return += r;
        const double a = env.applied_accel(v.slot);
        if (a > 0.0) {
          ++st.ego_accel_steps;
          st.ego_accel_sum += a;
        } else if (a < 0.0) {
          ++st.ego_decel_steps;
          st.ego_decel_sum += a;
        }
      } else if (role == Role::kTraffic) {
        st.traffic_return += r;
      }
    }
  }
  st.post_merge_collision = env.post_merge_collision();
  return st;
}

}  // namespace rampmerge::env
