#include "ideal/plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/assert.hpp"
#include "core/format.hpp"

namespace rampmerge::ideal {

namespace {}  // namespace

std::string Plan::describe() const {
  const std::string before =
      prefix.empty() ? "" : std::to_string(prefix.size()) + " steps decided, then ";
  if (switch_step == kNever || a1_mps2 == a2_mps2)
    return before + "const " + format::number(a1_mps2);
  return before + "bang " + format::number(a1_mps2) + " x" + std::to_string(switch_step) +
         " then " + format::number(a2_mps2);
}

std::vector<Plan> merge_strategies(const Limits& lim, int max_steps, const StrategyOptions& opt) {
  RM_ASSERT(opt.accel_step_mps2 > 0.0, "accel step must be positive");
  RM_ASSERT(opt.switch_stride >= 1, "switch stride must be positive");
  const double lo = lim.a_min_mps2;
  const double hi = lim.a_max_mps2;

  // constant plans: 0, then multiples of the step by |a|, then the bounds themselves
  std::vector<double> accels{0.0};
  const int n_hi = static_cast<int>(std::floor(hi / opt.accel_step_mps2 + 1e-9));
  const int n_lo = static_cast<int>(std::floor(-lo / opt.accel_step_mps2 + 1e-9));
  // i / (1 / step) gives the nearest double to a decimal multiple (3 / 10, not 3 * 0.1)
  const double inv = 1.0 / opt.accel_step_mps2;
  const bool decimal = std::abs(inv - std::round(inv)) < 1e-9;
  for (int i = 1; i <= std::max(n_hi, n_lo); ++i) {
    const double a = decimal ? static_cast<double>(i) / std::round(inv)
                             : static_cast<double>(i) * opt.accel_step_mps2;
    if (i <= n_hi) accels.push_back(std::min(a, hi));
    if (i <= n_lo) accels.push_back(std::max(-a, lo));
  }
  accels.push_back(hi);
  accels.push_back(lo);
  std::vector<Plan> plans;
  for (double a : accels) {
    // snap to the bounds and drop duplicates (the bounds are usually multiples of the step)
    if (std::abs(a - hi) < 1e-9) a = hi;
    if (std::abs(a - lo) < 1e-9) a = lo;
    const Plan p = Plan::constant(a);
    if (std::find(plans.begin(), plans.end(), p) == plans.end()) plans.push_back(p);
  }

  // bang-bang plans: every ordered pair of distinct extremes, every switch step
  const int k_max =
      opt.max_switch_step < 0 ? max_steps - 1 : std::min(opt.max_switch_step, max_steps - 1);
  const double extremes[3] = {lo, 0.0, hi};
  for (int k = opt.switch_stride; k <= k_max; k += opt.switch_stride) {
    for (double a1 : extremes) {
      for (double a2 : extremes) {
        if (a1 != a2) plans.push_back(Plan::bang_bang(a1, k, a2));
      }
    }
  }
  return plans;
}

}  // namespace rampmerge::ideal
