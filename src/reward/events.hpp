#pragma once

#include <ostream>
#include <vector>

#include "core/names.hpp"
#include "scenario/snapshot.hpp"

namespace rampmerge::reward {

using scenario::TrafficSnapshot;
using scenario::VehicleState;

// Where a collision happened (docs/model.md §6).
enum class CollisionKind {
  kMergePoint,  // a merge vehicle's front crossed the goal line while its body overlapped a
                // traffic-lane vehicle's body (checked at the interpolated crossing instant)
  kInLane,      // rear-end overlap of consecutive vehicles in one lane, at the end of a step
};
inline constexpr NameTable<CollisionKind, 2> kCollisionKindNames{
    {{{CollisionKind::kMergePoint, "merge_point"}, {CollisionKind::kInLane, "in_lane"}}}};
constexpr std::string_view to_string(CollisionKind k) { return kCollisionKindNames.name(k); }

// One collision between two vehicles.
struct Collision {
  int first_slot = -1;     // the lower slot
  int second_slot = -1;    // the higher slot
  int at_fault_slot = -1;  // the vehicle whose front was behind the other's front at contact
  CollisionKind kind = CollisionKind::kInLane;
  double overlap_m = 0.0;

  bool involves(int slot) const { return first_slot == slot || second_slot == slot; }
  bool operator==(const Collision&) const = default;
};

// A merge vehicle crossing the goal line inside a step.
struct Merge {
  int slot = -1;
  double time_in_step_s = 0.0;  // when its front reached the line, from the step's start

  bool operator==(const Merge&) const = default;
};

// What happened in one step.
struct StepEvents {
  std::vector<Collision> collisions;
  std::vector<Merge> merges;

  void clear() {
    collisions.clear();
    merges.clear();
  }
  bool collided(int slot) const {
    for (const auto& c : collisions) {
      if (c.involves(slot)) return true;
    }
    return false;
  }
  bool merged(int slot) const {
    for (const auto& m : merges) {
      if (m.slot == slot) return true;
    }
    return false;
  }
  bool operator==(const StepEvents&) const = default;
};

// Finds the step's merges and collisions from the snapshots before and after it. Overlaps must
// exceed `tolerance_m` (bodies that exactly touch do not collide). Positions inside the step
// follow SUMO's ballistic update. Pure: the ideal-table oracle calls it too.
void detect_events(const TrafficSnapshot& before, const TrafficSnapshot& after, double dt_s,
                   double tolerance_m, StepEvents& out);

// Overlap of the bodies [front_a - len_a, front_a] and [front_b - len_b, front_b] (<= 0: apart).
inline double body_overlap(double front_a, double len_a, double front_b, double len_b) {
  const double lo = front_a - len_a > front_b - len_b ? front_a - len_a : front_b - len_b;
  const double hi = front_a < front_b ? front_a : front_b;
  return hi - lo;
}

std::ostream& operator<<(std::ostream& os, const Collision& c);

}  // namespace rampmerge::reward
