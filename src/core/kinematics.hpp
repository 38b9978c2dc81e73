#pragma once

#include <algorithm>
#include <cmath>
#include <optional>

namespace rampmerge {

// Longitudinal limits shared by every vehicle (docs/model.md §2).
struct Limits {
  double dt_s = 0.1;         // simulation step [paper]
  double a_min_mps2 = -5.0;  // strongest braking [paper]
  double a_max_mps2 = 4.0;   // strongest acceleration [paper]
  double v_max_mps = 40.0;   // speed cap [default]

  bool operator==(const Limits&) const = default;
};

// Clips a commanded acceleration to [a_min, a_max]. NaN maps to 0.
inline double clip_accel(double a_mps2, const Limits& lim) {
  if (std::isnan(a_mps2)) return 0.0;
  return std::clamp(a_mps2, lim.a_min_mps2, lim.a_max_mps2);
}

// The speed after one step of acceleration a (already clipped): clip(v + a dt, 0, v_max).
inline double next_speed(double v_mps, double a_mps2, const Limits& lim) {
  return std::clamp(v_mps + a_mps2 * lim.dt_s, 0.0, lim.v_max_mps);
}

// The distance covered in one step by SUMO's ballistic update: (v + v') / 2 * dt.
inline double step_distance(double v_mps, double v_next_mps, double dt_s) {
  return 0.5 * (v_mps + v_next_mps) * dt_s;
}

// How close to the goal line a front that should land exactly on it may end up through rounding.
// Lane lengths that are not exact binary fractions (3.44 m junction lanes, OSM geometry) leave
// ~1e-14 m of error in SUMO's positions; without the tolerance such a front would stop a hair
// short of the line and merge one step late.
inline constexpr double kGoalTolerance_m = 1e-9;

// The merge rule (docs/model.md §2): a vehicle on the ramp at x moves into the traffic lane in the
// step that takes its front from v to v_next across (or onto) the goal line x = 0.
inline bool reaches_goal(double x_m, double v_mps, double v_next_mps, double dt_s) {
  return x_m + step_distance(v_mps, v_next_mps, dt_s) >= -kGoalTolerance_m;
}

// One vehicle's longitudinal state.
struct Motion {
  double x_m = 0.0;
  double v_mps = 0.0;

  bool operator==(const Motion&) const = default;
};

// Advances a vehicle by one step under commanded acceleration a, exactly as SUMO does.
inline Motion advance(const Motion& m, double a_mps2, const Limits& lim) {
  const double v1 = next_speed(m.v_mps, clip_accel(a_mps2, lim), lim);
  return {m.x_m + step_distance(m.v_mps, v1, lim.dt_s), v1};
}

// The position at time t in [0, dt] inside a step that goes from (x0, v0) to speed v1.
// SUMO's ballistic step is equivalent to the constant acceleration (v1 - v0) / dt over the step.
inline double position_within_step(double x0_m, double v0_mps, double v1_mps, double t_s,
                                   double dt_s) {
  const double a = (v1_mps - v0_mps) / dt_s;
  return x0_m + v0_mps * t_s + 0.5 * a * t_s * t_s;
}

// The time in (0, dt] at which a front moving from x0 < line to x1 >= line reaches the line,
// or nullopt if it does not cross in this step.
inline std::optional<double> crossing_time(double x0_m, double v0_mps, double x1_m, double v1_mps,
                                           double line_m, double dt_s) {
  if (!(x0_m < line_m && x1_m >= line_m)) return std::nullopt;
  const double a = (v1_mps - v0_mps) / dt_s;
  const double d = line_m - x0_m;  // > 0
  double t;
  if (std::abs(a) < 1e-12) {
    t = d / v0_mps;
  } else {
    // 0.5 a t^2 + v0 t - d = 0, smallest positive root, in the cancellation-free form
    const double disc = std::max(0.0, v0_mps * v0_mps + 2.0 * a * d);
    t = 2.0 * d / (v0_mps + std::sqrt(disc));
  }
  return std::clamp(t, 0.0, dt_s);
}

}  // namespace rampmerge
