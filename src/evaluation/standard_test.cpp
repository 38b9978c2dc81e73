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
    case EgoSpec::Kind::kIdeal:
    case EgoSpec::Kind::kCellPlan:
    case EgoSpec::Kind::kReplan: break;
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
        skipped_.push_back({p,
                            "reactive traffic needs a traffic network: with the fixed ego '" +
                                ego.text() + "', give --traffic-checkpoint PATH",
                            ""});
        continue;
      }
    }
    if (std::find(policies_.begin(), policies_.end(), p) == policies_.end()) policies_.push_back(p);
  }
  // the mixes: one with reactive traffic needs the traffic network too
  for (const config::TrafficMix& m : config.test.traffic_mixes) {
    if (m.has(TrafficPolicy::kReactive) && !reactive_) {
      if (traffic_checkpoint) {
        reactive_ = load_network_policy(*traffic_checkpoint, Network::kTraffic, config);
      } else if (ego.kind == EgoSpec::Kind::kCheckpoint) {
        reactive_ = load_network_policy(ego.checkpoint, Network::kTraffic, config);
      } else {
        skipped_.push_back({TrafficPolicy::kReactive,
                            "its reactive traffic needs a traffic network: with the fixed ego '" +
                                ego.text() + "', give --traffic-checkpoint PATH",
                            m.name()});
        continue;
      }
    }
    mixes_.push_back(m);
  }
  if (traffic_checkpoint && !reactive_) {
    // not needed by this config's policies, but a wrong path is still a mistake worth reporting
    if (!std::filesystem::exists(*traffic_checkpoint)) {
      throw CheckpointError("checkpoint '" + traffic_checkpoint->string() + "': no such file");
    }
  }
  if (policies_.empty() && mixes_.empty())
    throw ConfigError(where + ": no traffic policy of test.traffic_policies can be run");
}

int StandardTest::episodes_per_cell(TrafficPolicy p) const {
  return p == TrafficPolicy::kRandom ? config_.test.random_episodes : 1;
}

int StandardTest::episodes_per_cell(const config::TrafficMix& m) const {
  return m.has(TrafficPolicy::kRandom) ? config_.test.random_episodes : 1;
}

EvalTable StandardTest::empty_table() const {
  EvalTable t;
  t.ego = ego_spec_.text();
  t.grid = grid_;
  t.policies = policies_;
  t.mixes = mixes_;
  t.skipped = skipped_;
  t.speeds = config_.test.speeds_mps;
  return t;
}

ShardResults StandardTest::run(env::MergeEnv& env, const std::vector<size_t>& cells,
                               const std::function<void()>& on_cell, const EpisodeHook& hook) {
  env::Controllers controllers;
  const bool plays_plans = ego_spec_.kind == EgoSpec::Kind::kIdeal ||
                           ego_spec_.kind == EgoSpec::Kind::kCellPlan ||
                           ego_spec_.kind == EgoSpec::Kind::kReplan;
  controllers.merge = plays_plans ? &plan_ : ego_.get();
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
  const size_t cells_per_speed = grid_.size() / config_.test.speeds_mps.size();
  for (size_t c : cells) {
    const scenario::GridCell& cell = grid_.at(c);
    // seeds by the cell's index within its speed: every speed replays the same draws
    const uint64_t seed_cell = uint64_t(c % cells_per_speed);

    // the ideal tables' verdicts; the ideal, cell_plan and replan egos play the ego_vs_constant
    // plan against constant and reactive traffic
    const ideal::CellSolution sol = oracle_.solve(cell);
    CellIdeal verdict{
        int64_t(c), sol.cooperative.unavoidable, sol.ego_vs_constant.unavoidable, 0, {}};

    // the episodes of one row: `per_episode_bound`, the ideal ego plays each episode's best plan
    // and the row's bound counts the episodes no merge controller keeps free of a collision; the
    // cell_plan ego plays one plan, the best on as many other draws (stream "cell_plan/")
    auto run_row = [&](CellStats s, const scenario::Scenario& sc, const std::string& name, int n,
                       bool per_episode_bound) {
      s.cell = int64_t(c);
      const std::string stream = "test/" + name;
      plan_.set(sol.ego_vs_constant.ego, sol.ego_vs_constant.front_merge);
      const bool cell_plan = ego_spec_.kind == EgoSpec::Kind::kCellPlan && per_episode_bound;
      if (cell_plan) {
        std::vector<uint64_t> others(static_cast<size_t>(n));
        for (int e = 0; e < n; ++e)
          others[size_t(e)] =
              derive_seed(config_.seed, "cell_plan/" + name, seed_cell * uint64_t(n) + uint64_t(e));
        const ideal::SharedPlan p = oracle_.best_shared_plan(sc, others);
        plan_.set(p.ego, p.front_merge);
      }
      const int64_t interventions_before = shield ? shield->interventions() : 0;
      int64_t unavoidable = 0;
      std::vector<std::string> merge_vehicles;
      for (int e = 0; e < n; ++e) {
        const uint64_t seed =
            derive_seed(config_.seed, stream, seed_cell * uint64_t(n) + uint64_t(e));
        if (per_episode_bound) {
          // the best any merge controller could do knowing this episode's traffic; the ideal
          // ego plays exactly that
          const ideal::Verdict v = oracle_.solve_random_episode(sc, seed);
          unavoidable += v.unavoidable;
          if (ego_spec_.kind == EgoSpec::Kind::kReplan) {
            // decides as it goes, from what the episode has shown so far
            const ideal::Verdict r = oracle_.replan_episode(sc, seed);
            plan_.set(r.ego, r.front_merge);
          } else if (!cell_plan) {
            plan_.set(v.ego, v.front_merge);
          }
        }
        env::StepObserver* observer = hook ? hook(cell, name, e, seed) : nullptr;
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
      return unavoidable;
    };

    for (TrafficPolicy p : policies_) {
      CellStats s;
      s.policy = p;
      const bool random = p == TrafficPolicy::kRandom;
      const int64_t u = run_row(s, scenario::test_scenario(config_, cell, p),
                                std::string(config::to_string(p)), episodes_per_cell(p), random);
      if (random) verdict.ego_vs_random = u;
    }
    for (size_t m = 0; m < mixes_.size(); ++m) {
      CellStats s;
      s.mix = int(m);
      const int n = episodes_per_cell(mixes_[m]);
      const bool per_episode = mix_bound(mixes_[m]) == MixBound::kPerEpisode;
      const int64_t u = run_row(s, scenario::test_scenario(config_, cell, mixes_[m]),
                                mixes_[m].name(), n, per_episode);
      verdict.mix_bound.push_back(per_episode ? u : (sol.cooperative.unavoidable ? n : 0));
    }
    out.ideal.push_back(verdict);
    if (on_cell) on_cell();
  }
  return out;
}

}  // namespace rampmerge::evaluation
