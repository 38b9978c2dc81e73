#pragma once

#include <string_view>

#include "config/config.hpp"
#include "reward/events.hpp"

namespace rampmerge::reward {

// How an episode ended (docs/model.md §6).
enum class Outcome {
  kRunning,
  kSuccess,    // the ego crossed the goal line without a collision
  kCollision,  // a collision involving a merge vehicle: the ego, or in the full scene the
               // front merge vehicle, which the same merge network drives (docs/model.md §6)
  kTrafficCollision,  // a collision among traffic vehicles alone (it ends the episode too)
  kStall,             // max_steps without reaching the goal
};
inline constexpr NameTable<Outcome, 5> kOutcomeNames{
    {{{Outcome::kRunning, "running"},
      {Outcome::kSuccess, "success"},
      {Outcome::kCollision, "collision"},
      {Outcome::kTrafficCollision, "traffic_collision"},
      {Outcome::kStall, "stall"}}}};
constexpr std::string_view to_string(Outcome o) { return kOutcomeNames.name(o); }

// The episode-end rule after a step: any collision ends it (a merge collision if a merge vehicle
// of `after` is in it); the ego's merge ends it; so does the step limit. `after` is the snapshot
// the events were detected on: it gives each vehicle's role.
Outcome step_outcome(const StepEvents& events, const TrafficSnapshot& after, int steps_done,
                     int max_steps);

// True if one of the step's collisions involves a merge vehicle of `after`.
bool merge_collided(const StepEvents& events, const TrafficSnapshot& after);

// Whether an episode that ended (`outcome`) after a step with `events` ended for merge vehicle
// `slot` itself: its own collision, or for the ego its merge or a stall. Otherwise the end came
// from outside it: a traffic-only collision, the other merge vehicle's collision, or (for the
// full scene's front merge vehicle) the ego's merge (learner.bootstrap_external_ends).
bool own_end(const StepEvents& events, int slot, bool ego, Outcome outcome);

// One vehicle's reward for one step, as named terms in paper units.
struct RewardTerms {
  double action = 0.0;  // -action_weight * |a|
  double success =
      0.0;  // merge vehicles: their own merge; traffic: the episode ended without their collision
  double collision = 0.0;  // at fault or not
  double stall = 0.0;      // the ego, when the episode ends as a stall

  double total() const { return action + success + collision + stall; }
  bool operator==(const RewardTerms&) const = default;
};

// The reward of vehicle `slot` (merge vehicle if `merge`) that applied acceleration `accel_mps2`
// in a step with `events`, after which the episode is `outcome`.
RewardTerms step_reward(const config::RewardConfig& cfg, const StepEvents& events, int slot,
                        bool merge, bool ego, double accel_mps2, Outcome outcome);

}  // namespace rampmerge::reward
