#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "evaluation/eval_table.hpp"

namespace rampmerge::report {

// Where one ego stands on a standard test: its totals and (with ideal verdicts) the best
// achievable on the same episodes.
struct Standing {
  std::string ego;
  int64_t episodes = 0, collisions = 0, stalls = 0, traffic_collisions = 0;
  int64_t bound = -1;  // the fewest collisions any merge controller can have (-1: not known)
  int64_t unbounded_collisions = 0;  // of the collisions, those in rows no bound covers (`sumo`)

  bool operator==(const Standing&) const = default;
};
Standing standing_of(const evaluation::EvalTable& table);

// collisions.csv: one row per cell and traffic policy, grid order then policy order:
// gap,ramp_length,differential,policy,episodes,collisions,stalls,mean_accel,mean_decel,
// accel_steps,decel_steps. mean_accel is the mean a over the ego's steps with a > 0, mean_decel
// the mean |a| over its steps with a < 0 (m/s^2, 0 without such steps).
std::string collisions_csv(const evaluation::EvalTable& table);

// summary.json: totals, per policy and per gap (episodes, collisions, stalls,
// traffic_collisions, successes, the ego's mean accel/decel and step counts, and their
// occurrence difference accel_steps - decel_steps), skipped policies, and the excess over each
// ideal table (see README "Standard test"). Deterministic: no times, no host names.
std::string summary_json(const config::Config& config, const evaluation::EvalTable& table,
                         const std::vector<Standing>& standing = {});

// bounds.csv: per cell, the ideal verdicts (cooperative, ego_vs_constant, ego_only_vs_constant:
// 0/1; ego_vs_random: unavoidable random episodes), the cell's episodes over every policy, the
// fewest collisions any merge controller can have in them (best_achievable), the controller's
// collisions and their excess over that. Precondition: table.ideal is not empty.
std::string bounds_csv(const evaluation::EvalTable& table);

// DIR/safety.csv: per cell and policy, the merges (episodes in which the ego reached the traffic
// lane), RSS violations right after the merge, the mean time in violation per merge, the smallest
// RSS margin and TTC (empty when there was none), post-merge collisions and shield interventions.
std::string safety_csv(const evaluation::EvalTable& table);

// tables.md: the paper-style collision-frequency tables per gap, the policies mixed, then per
// policy; cells unavoidable in an ideal table are marked.
std::string tables_markdown(const config::Config& config, const evaluation::EvalTable& table,
                            const std::vector<Standing>& standing = {});

// The standing table: `mine`, the best achievable, then each of `others` (baselines tested on the
// same cells): collisions, stalls (and their share) and collisions above the best achievable.
std::string standing_markdown(const Standing& mine, const std::vector<Standing>& others);

// Writes collisions.csv, summary.json, tables.md and (with ideal verdicts) bounds.csv into `dir`,
// each atomically; with `standing` (baselines tested beside), tables.md opens with the standing
// table and summary.json gets it as "standing". Throws: IoError.
void write_test_report(const std::filesystem::path& dir, const config::Config& config,
                       const evaluation::EvalTable& table,
                       const std::vector<Standing>& standing = {});

}  // namespace rampmerge::report
