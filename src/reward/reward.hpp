#pragma once

#include <string_view>

#include "config/config.hpp"
#include "reward/events.hpp"

namespace rampmerge::reward {

// How an episode ended (SPEC section 6).
enum class Outcome {
  kRunning,
  kSuccess,           // the ego crossed the goal line without a collision
  kCollision,         // a collision involving the ego
  kTrafficCollision,  // a collision that does not involve the ego (it ends the episode too)
  kStall,             // max_steps without reaching the goal
};

std::string_view to_string(Outcome o);

// The episode-end rule after a step: any collision ends it; the ego's merge ends it; so does
// the step limit.
Outcome step_outcome(const StepEvents& events, int ego_slot, int steps_done, int max_steps);

// One vehicle's reward for one step, as named terms in paper units.
struct RewardTerms {
  double action = 0.0;     // -action_weight * |a|
  double success = 0.0;    // merge vehicles: their own merge; traffic: the episode ended without their collision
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
