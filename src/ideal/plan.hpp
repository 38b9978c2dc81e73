#pragma once

#include <climits>
#include <string>
#include <vector>

#include "core/kinematics.hpp"

namespace rampmerge::ideal {

// An open-loop acceleration plan: a1 in steps [0, switch_step), then a2. A constant plan never
// switches. Steps count from the episode start, as PolicyInput::step does.
//
// A plan may start with a `prefix`, the accelerations of steps [0, prefix.size()) already
// decided (Oracle::replan_episode commits its decisions so); its own steps then count from the
// prefix's end.
struct Plan {
  static constexpr int kNever = INT_MAX;

  double a1_mps2 = 0.0;
  double a2_mps2 = 0.0;
  int switch_step = kNever;
  std::vector<double> prefix;

  // The acceleration the plan commands in `step`.
  double accel(int step) const {
    if (!prefix.empty()) {
      if (size_t(step) < prefix.size()) return prefix[size_t(step)];
      step -= static_cast<int>(prefix.size());
    }
    return step < switch_step ? a1_mps2 : a2_mps2;
  }
  bool is_constant() const {
    return prefix.empty() && (switch_step == kNever || a1_mps2 == a2_mps2);
  }

  static Plan constant(double a_mps2) { return {a_mps2, a_mps2, kNever, {}}; }
  static Plan bang_bang(double a1_mps2, int switch_step, double a2_mps2) {
    return {a1_mps2, a2_mps2, switch_step, {}};
  }

  // "const 0", "const -1.5", "bang -5 x12 then 4", "13 steps decided, then const 0" (for tables
  // and messages).
  std::string describe() const;

  bool operator==(const Plan&) const = default;
};

// How fine the strategy set is. The defaults are the documented search of README.
struct StrategyOptions {
  double accel_step_mps2 = 0.1;  // constant plans: every multiple of this in [a_min, a_max]
  int switch_stride = 1;         // bang-bang plans: every switch step k = stride, 2 stride, ...
  int max_switch_step = -1;      // the largest k (-1: up to max_steps - 1)
};

// The merge vehicles' strategy set, gentlest first: the constant plans ordered by |a| (0 first,
// then +-step, ...), then the bang-bang plans a1 for k steps then a2, a1 != a2 in
// {a_min, 0, a_max}, by k. "Brake to a stop" is the constant plan a_min. Bang-bang plans whose
// switch comes after the constant a1 plan has already ended the episode are pruned by the oracle.
std::vector<Plan> merge_strategies(const Limits& lim, int max_steps, const StrategyOptions& opt);

}  // namespace rampmerge::ideal
