#include "reward/events.hpp"

#include <algorithm>
#include <array>

#include "core/kinematics.hpp"

namespace rampmerge::reward {

using scenario::LaneGroup;

namespace {

void add(StepEvents& out, int a, int b, int at_fault, CollisionKind kind, double overlap) {
  const int lo = std::min(a, b);
  const int hi = std::max(a, b);
  for (const Collision& c : out.collisions) {
    if (c.first_slot == lo && c.second_slot == hi) return;  // one pair, one collision
  }
  out.collisions.push_back({lo, hi, at_fault, kind, overlap});
}

}  // namespace

void detect_events(const TrafficSnapshot& before, const TrafficSnapshot& after, double dt_s,
                   double tolerance_m, StepEvents& out) {
  out.clear();

  // merges, and the merge-point check at each crossing instant
  for (const VehicleState& m1 : after.vehicles) {
    if (!scenario::is_merge(m1.role)) continue;
    const VehicleState* m0 = before.find(m1.slot);
    // the bridge moves a merge vehicle to the traffic lane in the step its front reaches the line
    if (m0 == nullptr || m0->lane != LaneGroup::kRamp || m1.lane != LaneGroup::kTraffic) continue;
    const auto crossing = crossing_time(m0->x_m, m0->speed_mps, m1.x_m, m1.speed_mps, 0.0, dt_s);
    // (without a crossing, rounding put the front a hair off the line)
    const double t = crossing.value_or(m0->x_m >= 0.0 ? 0.0 : dt_s);
    out.merges.push_back({m1.slot, t});
    for (const VehicleState& o1 : after.vehicles) {
      if (o1.slot == m1.slot) continue;
      const VehicleState* o0 = before.find(o1.slot);
      if (o0 == nullptr || o0->lane != LaneGroup::kTraffic) continue;
      const double xo = position_within_step(o0->x_m, o0->speed_mps, o1.speed_mps, t, dt_s);
      const double ov = body_overlap(0.0, m1.length_m, xo, o1.length_m);
      if (ov > tolerance_m) {
        // the vehicle whose front is behind the other's front is at fault; on level fronts the
        // merge vehicle counts as ahead (as SUMO orders them after the lane change)
        add(out, m1.slot, o1.slot, xo <= 0.0 ? o1.slot : m1.slot, CollisionKind::kMergePoint, ov);
      }
    }
  }

  // in-lane rear-end overlaps at the end of the step, lane by lane, consecutive by front position
  std::array<const VehicleState*, 256> small;
  std::vector<const VehicleState*> large;
  for (LaneGroup lane : {LaneGroup::kRamp, LaneGroup::kTraffic}) {
    const VehicleState** order = small.data();
    size_t n = 0;
    for (const VehicleState& v : after.vehicles) n += v.lane == lane;
    if (n > small.size()) {
      large.resize(n);
      order = large.data();
    }
    n = 0;
    for (const VehicleState& v : after.vehicles) {
      if (v.lane == lane) order[n++] = &v;
    }
    // rear to front; on level fronts a merge vehicle counts as ahead of a traffic vehicle
    std::sort(order, order + n, [](const VehicleState* a, const VehicleState* b) {
      if (a->x_m != b->x_m) return a->x_m < b->x_m;
      if (scenario::is_merge(a->role) != scenario::is_merge(b->role))
        return !scenario::is_merge(a->role);
      return a->slot < b->slot;
    });
    for (size_t i = 1; i < n; ++i) {
      const VehicleState& rear = *order[i - 1];
      const VehicleState& front = *order[i];
      const double ov = body_overlap(rear.x_m, rear.length_m, front.x_m, front.length_m);
      if (ov > tolerance_m) add(out, rear.slot, front.slot, rear.slot, CollisionKind::kInLane, ov);
    }
  }
}

std::ostream& operator<<(std::ostream& os, const Collision& c) {
  return os << to_string(c.kind) << " collision of slots " << c.first_slot << " and "
            << c.second_slot << " (at fault: " << c.at_fault_slot << ", overlap " << c.overlap_m
            << " m)";
}

}  // namespace rampmerge::reward
