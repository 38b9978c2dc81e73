#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::evaluation {

using config::TrafficPolicy;

// What the ego did in the episodes of one cell under one traffic policy.
struct CellStats {
  int64_t cell = 0;  // index into the grid (scenario::test_grid order)
  TrafficPolicy policy = TrafficPolicy::kConstant;
  int mix = -1;  // mixed traffic: index into EvalTable::mixes (`policy` unused); -1: every traffic
                 // vehicle drives `policy` (the paper's rows)
  int64_t episodes = 0;
  int64_t collisions = 0;          // episodes that ended in a merge collision (docs/model.md §6):
                                   // the ego's, or the full scene's front merge vehicle's
  int64_t front_collisions = 0;    // of those, the front merge vehicle's alone (ego not in it)
  int64_t stalls = 0;              // episodes in which the ego did not reach the goal in time
  int64_t traffic_collisions = 0;  // episodes ended by a collision among traffic vehicles alone
  int64_t successes = 0;
  int64_t steps = 0;
  int64_t accel_steps = 0;  // ego steps with a > 0
  int64_t decel_steps = 0;  // ego steps with a < 0
  double accel_sum = 0.0;   // sum of a over the accel steps (m/s^2)
  double decel_sum = 0.0;   // sum of |a| over the decel steps (m/s^2)
  // safety (docs/model.md §8, "Safety"), over the episodes in which the ego reached the traffic
  // lane (merged, with or without a collision)
  int64_t post_merge_collisions = 0;  // merge-vehicle collisions in the post-merge horizon
  int64_t merges = 0;                 // episodes in which the ego reached the traffic lane
  int64_t rss_violations = 0;         // of those, RSS violated right after the merge
  double rss_violation_time_s = 0.0;  // summed time in RSS violation from the merge on
  double rss_min_margin_m = std::numeric_limits<double>::infinity();  // smallest RSS margin
  double min_ttc_s = std::numeric_limits<double>::infinity();         // smallest TTC
  int64_t shield_interventions = 0;  // steps the RSS shield replaced the ego's action
  // SUMO's SSM device on the merge vehicles (`test --ssm`), over every episode of the row: the
  // conflicts it logged, their smallest TTC and PET and largest DRAC (safety.ssm_* thresholds)
  bool ssm = false;  // measured
  int64_t ssm_conflicts = 0;
  double ssm_min_ttc_s = std::numeric_limits<double>::infinity();
  double ssm_max_drac_mps2 = 0.0;
  double ssm_min_pet_s = std::numeric_limits<double>::infinity();

  // Mean acceleration over the accel steps, mean deceleration (a positive magnitude) over the
  // decel steps; 0 without such steps.
  double mean_accel() const { return accel_steps ? accel_sum / double(accel_steps) : 0.0; }
  double mean_decel() const { return decel_steps ? decel_sum / double(decel_steps) : 0.0; }

  bool operator==(const CellStats&) const = default;
};

// The ideal tables' verdict on one cell, carried with the results (computed beside them).
struct CellIdeal {
  int64_t cell = 0;
  bool cooperative = false;          // unavoidable in the cooperative table
  bool ego_vs_constant = false;      // unavoidable in the ego_vs_constant table
  int64_t ego_vs_random = 0;         // random-traffic episodes no merge controller keeps free of a
                                     // merge collision (ideal::Oracle::solve_random_episode); 0 if
                                     // random traffic was not run
  std::vector<int64_t> mix_bound{};  // per mix of the test (EvalTable::mixes): the fewest merge
                                     // collisions any merge controller can have in its episodes
                                     // (see MixBound)

  bool operator==(const CellIdeal&) const = default;
};

// The fewest merge collisions any merge controller can have in `episodes` episodes of one cell
// under traffic policy `p` (docs/model.md §8, best achievable): ego_vs_constant against constant
// traffic, ego_vs_random (the unavoidable episodes, knowing their draws) against random traffic,
// the cooperative table against reactive traffic (a learned controller that could make room).
// nullopt against `sumo` traffic: the oracle's kinematics do not cover SUMO's drivers (their
// car-following and lane changes), so no bound is known and their rows are left out of every
// comparison with the ideal tables.
std::optional<int64_t> best_achievable(const CellIdeal& ideal, TrafficPolicy p, int64_t episodes);

// The same for one row of a table, a paper row or a mix (CellIdeal::mix_bound; a mix never
// holds `sumo` traffic, config refuses it).
std::optional<int64_t> best_achievable(const CellIdeal& ideal, const CellStats& row);

// Which bound covers a mix: with a reactive vehicle, the cooperative table (the reactive vehicle
// could make room, as for the reactive rows; a loose bound, since the mix's rule-based vehicles do
// not); otherwise the per-episode search against the mix's constant and random vehicles knowing
// the episode's draws (ideal::Oracle::solve_random_episode, a clairvoyant bound as for random
// traffic). No mix uses ego_vs_constant: its traffic is not all constant.
enum class MixBound { kCooperative, kPerEpisode };
MixBound mix_bound(const config::TrafficMix& mix);
std::string_view to_string(MixBound b);

// A traffic policy (or mix) of the test config that was not run, and why.
struct SkippedPolicy {
  TrafficPolicy policy = TrafficPolicy::kReactive;
  std::string reason;
  std::string mix{};  // the mix's name, or empty: `policy`

  std::string name() const { return mix.empty() ? std::string(config::to_string(policy)) : mix; }

  bool operator==(const SkippedPolicy&) const = default;
};

// The results of one standard test: per cell and policy, in grid order then policy order.
struct EvalTable {
  std::string ego;  // the ego spec, as given
  std::vector<scenario::GridCell> grid;
  std::vector<TrafficPolicy> policies;    // run, in config order
  std::vector<config::TrafficMix> mixes;  // run, in config order (test.traffic_mixes)
  std::vector<SkippedPolicy> skipped;
  std::vector<CellStats> rows;   // grid.size() * rows_per_cell(): per cell the policies, then mixes
  std::vector<CellIdeal> ideal;  // grid.size(), or empty if not computed
  std::vector<double> speeds;    // the grid's speeds (test.speeds_mps), in config order

  size_t rows_per_cell() const { return policies.size() + mixes.size(); }
  // Row `i` of a cell: policy i, then mix i - policies.size().
  const CellStats& at(size_t cell, size_t i) const { return rows[cell * rows_per_cell() + i]; }
  // The traffic of row `i` of a cell: "constant", or a mix's "constant+random".
  std::string row_name(size_t i) const;
  std::string row_name(const CellStats& r) const;
  // Whether the grid has a speed axis (more than one speed): the outputs then carry the speed.
  bool several_speeds() const { return speeds.size() > 1; }
  bool operator==(const EvalTable&) const = default;
};

// The partial results of one worker process, as exact text (doubles as hex floats), so that a
// table merged from shards is bit-identical to one computed in one process.
struct ShardResults {
  std::vector<CellStats> rows;
  std::vector<CellIdeal> ideal;
  // Per row, the SUMO ids of its episodes' merge vehicles, for SUMO's SSM output
  // (evaluation::fold_ssm); known to the process that ran them only, so neither serialized nor
  // compared.
  std::vector<std::vector<std::string>> merge_vehicles;

  bool operator==(const ShardResults& o) const { return rows == o.rows && ideal == o.ideal; }
};
std::string serialize(const ShardResults& shard);
// Throws: IoError naming `source` and the line when the text is malformed.
ShardResults parse_shard(const std::string& text, const std::string& source);

// Puts the rows and ideal verdicts of shards into grid order. Throws: Error if a cell or
// (cell, policy) row is missing or given twice.
void assemble(EvalTable& table, const std::vector<ShardResults>& shards);

// The cells worker `index` of `count` runs: index, index + count, ... (interleaved, so that
// every worker gets its share of short and long ramps).
std::vector<size_t> shard_cells(size_t grid_size, int index, int count);

}  // namespace rampmerge::evaluation
