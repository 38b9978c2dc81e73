#include "safety/shield.hpp"

#include <cmath>

#include "core/assert.hpp"

namespace rampmerge::safety {

std::optional<double> predicted_merge_margin(const TrafficSnapshot& snap, const VehicleState& self,
                                             double a_mps2, const Limits& lim, int steps_left,
                                             const RssParams& p) {
  Motion m{self.x_m, self.speed_mps};
  for (int k = 1; k <= steps_left; ++k) {
    const double v1 = next_speed(m.v_mps, clip_accel(a_mps2, lim), lim);
    const bool merges = reaches_goal(m.x_m, m.v_mps, v1, lim.dt_s);
    m = {m.x_m + step_distance(m.v_mps, v1, lim.dt_s), v1};
    if (!merges) continue;
    // the predicted snapshot at the merge: the vehicle in the traffic lane, traffic moved on
    const double t = k * lim.dt_s;
    TrafficSnapshot at;
    at.vehicles.reserve(snap.vehicles.size());
    for (const VehicleState& v : snap.vehicles) {
      if (v.slot == self.slot) continue;
      if (v.lane != scenario::LaneGroup::kTraffic) continue;
      VehicleState moved = v;
      moved.x_m += v.speed_mps * t;
      at.vehicles.push_back(moved);
    }
    VehicleState me = self;
    me.lane = scenario::LaneGroup::kTraffic;
    me.x_m = m.x_m;
    me.speed_mps = m.v_mps;
    return check_in_traffic_lane(at, me, p).margin_m();
  }
  return std::nullopt;
}

RssShield::RssShield(policy::Policy& inner, const Limits& lim, int max_steps, const RssParams& p,
                     config::ShieldFallback fallback, int grid_points)
    : inner_(inner),
      lim_(lim),
      max_steps_(max_steps),
      params_(p),
      fallback_(fallback),
      grid_points_(grid_points) {
  RM_ASSERT(grid_points_ >= 2, "the shield's action grid needs two points or more");
}

double RssShield::act(const policy::PolicyInput& in, Rng& rng) {
  const double proposed = clip_accel(inner_.act(in, rng), lim_);
  if (!scenario::is_merge(in.self.role) || in.self.lane != scenario::LaneGroup::kRamp) {
    return proposed;
  }
  const int steps_left = max_steps_ - in.step;
  const auto m0 = predicted_merge_margin(in.snap, in.self, proposed, lim_, steps_left, params_);
  if (!m0 || *m0 >= 0.0) return proposed;  // no violation predicted: leave it alone

  // the RSS-safe action closest to the controller's, else (mode permitting) the least violating
  double best = proposed;
  double best_margin = *m0;
  bool safe_found = false;
  for (int i = 0; i < grid_points_; ++i) {
    const double a =
        lim_.a_min_mps2 + (lim_.a_max_mps2 - lim_.a_min_mps2) * double(i) / (grid_points_ - 1);
    const auto m = predicted_merge_margin(in.snap, in.self, a, lim_, steps_left, params_);
    if (!m) continue;
    const bool safe = *m >= 0.0;
    if (safe) {
      if (!safe_found || std::abs(a - proposed) < std::abs(best - proposed)) best = a;
      safe_found = true;
    } else if (!safe_found && fallback_ == config::ShieldFallback::kLeastViolating &&
               *m > best_margin) {
      best = a;
      best_margin = *m;
    }
  }
  if (best != proposed) ++interventions_;
  return best;
}

}  // namespace rampmerge::safety
