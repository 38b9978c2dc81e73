#include "safety/rss.hpp"

#include <algorithm>

namespace rampmerge::safety {

double rss_safe_distance(double v_rear_mps, double v_front_mps, const RssParams& p) {
  const double v_r = v_rear_mps;
  const double reach = v_r + p.rho_s * p.a_max_mps2;
  const double d = v_r * p.rho_s + 0.5 * p.a_max_mps2 * p.rho_s * p.rho_s +
                   reach * reach / (2.0 * p.b_min_mps2) -
                   v_front_mps * v_front_mps / (2.0 * p.b_max_mps2);
  return std::max(0.0, d);
}

double time_to_collision(double gap_m, double v_rear_mps, double v_front_mps) {
  // bodies already in contact have collided, whatever their speeds (as SUMO's SSM device says)
  if (gap_m <= 0.0) return 0.0;
  const double closing = v_rear_mps - v_front_mps;
  if (!(closing > 0.0)) return kInf;
  return gap_m / closing;
}

RssCheck check_in_traffic_lane(const TrafficSnapshot& snap, const VehicleState& self,
                               const RssParams& p) {
  RssCheck c;
  const VehicleState* leader = nullptr;
  const VehicleState* follower = nullptr;
  for (const VehicleState& v : snap.vehicles) {
    if (v.slot == self.slot || v.lane != scenario::LaneGroup::kTraffic) continue;
    if (v.x_m > self.x_m || (v.x_m == self.x_m && v.slot < self.slot)) {
      if (leader == nullptr || v.x_m < leader->x_m) leader = &v;
    } else if (follower == nullptr || v.x_m > follower->x_m) {
      follower = &v;
    }
  }
  if (leader != nullptr) {
    const double gap = leader->x_m - leader->length_m - self.x_m;
    c.front_margin_m = gap - rss_safe_distance(self.speed_mps, leader->speed_mps, p);
    c.ttc_s = time_to_collision(gap, self.speed_mps, leader->speed_mps);
    c.leader_slot = leader->slot;
  }
  if (follower != nullptr) {
    const double gap = self.x_m - self.length_m - follower->x_m;
    c.rear_margin_m = gap - rss_safe_distance(follower->speed_mps, self.speed_mps, p);
    c.ttc_s = std::min(c.ttc_s, time_to_collision(gap, follower->speed_mps, self.speed_mps));
    c.follower_slot = follower->slot;
  }
  return c;
}

void observe_ego(const TrafficSnapshot& snap, int ego_slot, double dt_s, const RssParams& p,
                 EpisodeSafety& acc) {
  const VehicleState* ego = snap.find(ego_slot);
  if (ego == nullptr || ego->lane != scenario::LaneGroup::kTraffic) return;
  const RssCheck c = check_in_traffic_lane(snap, *ego, p);
  if (!acc.merged) {
    acc.merged = true;
    acc.violated_at_merge = c.violated();
    acc.margin_at_merge_m = c.margin_m();
  }
  if (c.violated()) acc.violation_time_s += dt_s;
  acc.min_margin_m = std::min(acc.min_margin_m, c.margin_m());
  acc.min_ttc_s = std::min(acc.min_ttc_s, c.ttc_s);
}

}  // namespace rampmerge::safety
