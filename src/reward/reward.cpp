#include "reward/reward.hpp"

#include <cmath>

namespace rampmerge::reward {

bool merge_collided(const StepEvents& events, const TrafficSnapshot& after) {
  for (const Collision& c : events.collisions) {
    for (int slot : {c.first_slot, c.second_slot}) {
      const VehicleState* v = after.find(slot);
      if (v != nullptr && scenario::is_merge(v->role)) return true;
    }
  }
  return false;
}

bool own_end(const StepEvents& events, int slot, bool ego, Outcome outcome) {
  if (events.collided(slot)) return true;
  return ego && (outcome == Outcome::kSuccess || outcome == Outcome::kStall);
}

Outcome step_outcome(const StepEvents& events, const TrafficSnapshot& after, int steps_done,
                     int max_steps) {
  if (!events.collisions.empty()) {
    return merge_collided(events, after) ? Outcome::kCollision : Outcome::kTrafficCollision;
  }
  for (const Merge& m : events.merges) {
    const VehicleState* v = after.find(m.slot);
    if (v != nullptr && v->role == scenario::Role::kEgo) return Outcome::kSuccess;
  }
  if (steps_done >= max_steps) return Outcome::kStall;
  return Outcome::kRunning;
}

RewardTerms step_reward(const config::RewardConfig& cfg, const StepEvents& events, int slot,
                        bool merge, bool ego, double accel_mps2, Outcome outcome) {
  RewardTerms r;
  r.action = -cfg.action_weight * std::abs(accel_mps2);
  bool hit = false;
  for (const Collision& c : events.collisions) {
    if (!c.involves(slot)) continue;
    hit = true;
    r.collision += c.at_fault_slot == slot ? cfg.collision_at_fault : cfg.collision_not_at_fault;
  }
  if (merge) {
    if (events.merged(slot) && !hit) r.success = cfg.success;
    if (ego && outcome == Outcome::kStall) r.stall = cfg.stall;
  } else if (outcome != Outcome::kRunning && !hit) {
    r.success = cfg.success;
  }
  return r;
}

}  // namespace rampmerge::reward
