#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "env/runner.hpp"
#include "evaluation/ego_spec.hpp"
#include "evaluation/eval_table.hpp"
#include "evaluation/plan_policy.hpp"
#include "ideal/oracle.hpp"
#include "policy/policy.hpp"

namespace rampmerge::evaluation {

// The standard test of docs/model.md §8: every cell of the config's grid under each traffic
// policy of test.traffic_policies (constant and reactive: one deterministic episode; random:
// test.random_episodes seeded episodes), then each mix of test.traffic_mixes (random_episodes
// episodes when it holds random traffic, else one), the ego driven by `ego` without exploration
// noise.
//
// Episode e of a cell under policy (or mix) p is seeded with derive_seed(seed, "test/<p>", k *
// episodes_per_cell + e), k the cell's index among the cells of its speed, so a cell's results do
// not depend on which process runs it, or when, nor on which other speeds the grid holds (every
// speed replays the same draws).
//
//   StandardTest test(config, EgoSpec::parse("constant"), std::nullopt);
//   ShardResults r = test.run(env, cells, on_cell);
class StandardTest {
 public:
  // Resolves the controllers; reactive traffic needs a traffic network (the ego's checkpoint, or
  // `traffic_checkpoint`), else it is skipped (see skipped()). Starts no SUMO. `custom_ego`, if
  // given, drives the merge vehicles instead of the fixed policy `ego` names (a controller made
  // in code, such as a Python callable); `ego` must then be a fixed spec, whose name the table
  // carries. Throws: ConfigError (empty grid, no policy left to run), CheckpointError (a
  // checkpoint file that is missing or cannot be read).
  StandardTest(const config::Config& config, const EgoSpec& ego,
               const std::optional<std::filesystem::path>& traffic_checkpoint,
               std::unique_ptr<policy::Policy> custom_ego = nullptr);

  StandardTest(const StandardTest&) = delete;
  StandardTest& operator=(const StandardTest&) = delete;

  // With the shield on, the merge controller acts through safety::RssShield (docs/model.md §8,
  // "Safety"), and each row counts the shield's interventions.
  void set_rss_shield(bool on) { rss_shield_ = on; }

  // Whether the episodes measure the safety figures [on] (env::EpisodeRunner::set_safety); off
  // only to time what they cost (bench/safety), with every safety column 0.
  void set_rss_evaluation(bool on) { rss_evaluation_ = on; }

  const std::vector<scenario::GridCell>& grid() const { return grid_; }
  const std::vector<TrafficPolicy>& policies() const { return policies_; }
  const std::vector<config::TrafficMix>& mixes() const { return mixes_; }
  const std::vector<SkippedPolicy>& skipped() const { return skipped_; }
  int episodes_per_cell(TrafficPolicy p) const;
  int episodes_per_cell(const config::TrafficMix& m) const;

  // A table with the test's identity (ego, grid, policies, skipped) and no results yet.
  EvalTable empty_table() const;

  // An observer for one episode (captures), or nullptr: given the cell, the traffic (a policy's
  // or a mix's name), the episode within the cell and the episode's seed.
  using EpisodeHook = std::function<env::StepObserver*(
      const scenario::GridCell&, const std::string& traffic, int episode, uint64_t seed)>;

  // Runs the given cells (indices into grid()) in `env`, with each cell's ideal verdicts;
  // `on_cell` is called after each cell, `hook` before each episode. Throws: SumoError.
  ShardResults run(env::MergeEnv& env, const std::vector<size_t>& cells,
                   const std::function<void()>& on_cell = {}, const EpisodeHook& hook = {});

 private:
  const config::Config& config_;
  EgoSpec ego_spec_;
  std::vector<scenario::GridCell> grid_;
  std::vector<TrafficPolicy> policies_;
  std::vector<config::TrafficMix> mixes_;
  std::vector<SkippedPolicy> skipped_;
  std::unique_ptr<policy::Policy> ego_;  // fixed or network
  PlanPolicy plan_;                      // the ideal ego
  std::unique_ptr<policy::Policy> constant_, random_, reactive_;
  ideal::Oracle oracle_;
  bool rss_shield_ = false;
  bool rss_evaluation_ = true;
};

}  // namespace rampmerge::evaluation
