#include "evaluation/standard_test.hpp"

#include <algorithm>
#include <cmath>

#include "core/assert.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "env/runner.hpp"
#include "evaluation/network_policy.hpp"
#include "safety/shield.hpp"

namespace rampmerge::evaluation {

StandardTest::StandardTest(const config::Config& config, const EgoSpec& ego,
                           const std::optional<std::filesystem::path>& traffic_checkpoint,
                           std::unique_ptr<policy::Policy> custom_ego)
    : config_(config), ego_spec_(ego), grid_(scenario::test_grid(config.test)), oracle_(config) {
  const std::string where = config.source_file.empty() ? "the config" : config.source_file.string();
  if (grid_.empty())
    throw ConfigError(where +
                      ": the test grid is empty (test.gaps_m, test.ramp_lengths_m "
                      "and test.differentials_m must each list at least one value)");
  const Limits& lim = config.scene.limits;

  // the merge controller; checkpoints are opened now, before any SUMO starts
  RM_ASSERT(!custom_ego || ego.kind == EgoSpec::Kind::kFixed, "a custom ego has a fixed spec");
  switch (ego.kind) {
    case EgoSpec::Kind::kFixed:
      ego_ = custom_ego ? std::move(custom_ego) : policy::make_fixed_ego_policy(ego.name, lim);
      break;
    case EgoSpec::Kind::kIdeal: break;
    case EgoSpec::Kind::kCheckpoint:
      ego_ = load_network_policy(ego.checkpoint, Network::kMerge, config);
      break;
  }

  // the traffic controllers: reactive traffic drives with a trained traffic network
  constant_ = policy::make_traffic_policy(TrafficPolicy::kConstant, lim);
  random_ = policy::make_traffic_policy(TrafficPolicy::kRandom, lim);
  for (TrafficPolicy p : config.test.traffic_policies) {
    if (p == TrafficPolicy::kReactive && !reactive_) {
      if (traffic_checkpoint) {
        reactive_ = load_network_policy(*traffic_checkpoint, Network::kTraffic, config);
      } else if (ego.kind == EgoSpec::Kind::kCheckpoint) {
        reactive_ = load_network_policy(ego.checkpoint, Network::kTraffic, config);
      } else {
        skipped_.push_back({p, "reactive traffic needs a traffic network: with the fixed ego '" +
                                   ego.text() + "', give --traffic-checkpoint PATH"});
        continue;
      }
    }
    if (std::find(policies_.begin(), policies_.end(), p) == policies_.end()) policies_.push_back(p);
  }
  if (traffic_checkpoint && !reactive_) {
    // not needed by this config's policies, but a wrong path is still a mistake worth reporting
    if (!std::filesystem::exists(*traffic_checkpoint)) {
      throw CheckpointError("checkpoint '" + traffic_checkpoint->string() + "': no such file");
    }
  }
  if (policies_.empty())
    throw ConfigError(where + ": no traffic policy of test.traffic_policies can be run");
}

int StandardTest::episodes_per_cell(TrafficPolicy p) const {
  return p == TrafficPolicy::kRandom ? config_.test.random_episodes : 1;
}

EvalTable StandardTest::empty_table() const {
  EvalTable t;
  t.ego = ego_spec_.text();
  t.grid = grid_;
  t.policies = policies_;
  t.skipped = skipped_;
  return t;
}

ShardResults StandardTest::run(env::MergeEnv& env, const std::vector<size_t>& cells,
                               const std::function<void()>& on_cell, const EpisodeHook& hook) {
  env::Controllers controllers;
  controllers.merge = ego_spec_.kind == EgoSpec::Kind::kIdeal ? &plan_ : ego_.get();
  controllers.traffic = {constant_.get(), random_.get(), reactive_.get()};
  std::optional<safety::RssShield> shield;
  if (rss_shield_) {
    safety::RssParams p = safety::rss_params(config_.safety);
    p.rho_s = config_.safety.shield_rho_s;
    shield.emplace(*controllers.merge, config_.scene.limits, config_.scene.max_steps, p,
                   config_.safety.shield_fallback);
    controllers.merge = &*shield;
  }
  const double dt = config_.scene.limits.dt_s;
  env.set_post_merge_steps(int(std::lround(config_.test.post_merge_s / dt)));
  // the test's conditions (an under-powered ego, sensor noise only if asked for) hold while it
  // runs; the environment goes back to what it was after, also when an episode throws
  struct InTest {
    env::MergeEnv& env;
    bool before;
    ~InTest() { env.set_in_test(before); }
  } in_test{env, env.in_test()};
  env.set_in_test(true);

  ShardResults out;
  env::EpisodeRunner runner;
  runner.set_safety(rss_evaluation_);
  for (size_t c : cells) {
    const scenario::GridCell& cell = grid_.at(c);

    // the ideal tables' verdicts; the ideal ego plays the ego_vs_constant plan
    const ideal::CellSolution sol = oracle_.solve(cell);
    CellIdeal verdict{int64_t(c), sol.cooperative.unavoidable, sol.ego_vs_constant.unavoidable, 0};

    for (TrafficPolicy p : policies_) {
      CellStats s;
      s.cell = int64_t(c);
      s.policy = p;
      const scenario::Scenario sc = scenario::test_scenario(config_, cell, p);
      const int n = episodes_per_cell(p);
      const std::string stream = "test/" + std::string(config::to_string(p));
      plan_.set(sol.ego_vs_constant.ego, sol.ego_vs_constant.front_merge);
      const int64_t interventions_before = shield ? shield->interventions() : 0;
      std::vector<std::string> merge_vehicles;
      for (int e = 0; e < n; ++e) {
        const uint64_t seed =
            derive_seed(config_.seed, stream, uint64_t(c) * uint64_t(n) + uint64_t(e));
        if (p == TrafficPolicy::kRandom) {
          // the best any merge controller could do knowing this episode's traffic; the ideal
          // ego plays exactly that
          const ideal::Verdict v = oracle_.solve_random_episode(sc, seed);
          verdict.ego_vs_random += v.unavoidable;
          plan_.set(v.ego, v.front_merge);
        }
        env::StepObserver* observer = hook ? hook(cell, p, e, seed) : nullptr;
        const env::EpisodeStats st = runner.run(env, sc, seed, controllers, observer);
        for (int slot = 0; slot < env.num_slots(); ++slot) {
          if (env.spec(slot).role != scenario::Role::kTraffic)
            merge_vehicles.push_back(env.bridge().vehicle_id(slot));
        }
        ++s.episodes;
        s.steps += st.steps;
        s.collisions += st.outcome == reward::Outcome::kCollision;
        s.front_collisions += st.front_collision;
        s.stalls += st.outcome == reward::Outcome::kStall;
        s.traffic_collisions += st.outcome == reward::Outcome::kTrafficCollision;
        s.successes += st.outcome == reward::Outcome::kSuccess;
        s.accel_steps += st.ego_accel_steps;
        s.decel_steps += st.ego_decel_steps;
        s.accel_sum += st.ego_accel_sum;
        s.decel_sum -= st.ego_decel_sum;
        s.post_merge_collisions += st.post_merge_collision;
        if (st.safety.merged) {
          ++s.merges;
          s.rss_violations += st.safety.violated_at_merge;
          s.rss_violation_time_s += st.safety.violation_time_s;
          s.rss_min_margin_m = std::min(s.rss_min_margin_m, st.safety.min_margin_m);
          s.min_ttc_s = std::min(s.min_ttc_s, st.safety.min_ttc_s);
        }
      }
      if (shield) s.shield_interventions = shield->interventions() - interventions_before;
      out.rows.push_back(s);
      out.merge_vehicles.push_back(std::move(merge_vehicles));
    }
    out.ideal.push_back(verdict);
    if (on_cell) on_cell();
  }
  return out;
}

}  // namespace rampmerge::evaluation
