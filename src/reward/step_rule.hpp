#pragma once

// What one step means, in one place (docs/model.md §2 and §6). MergeEnv (SUMO in the loop), the
// replayer (which compares a capture with what SUMO does again) and the ideal-table oracle's
// rollout (SUMO-free) all call these; only how a vehicle gets from one snapshot to the next
// differs between them: SUMO, or advance() below, which SUMO's ballistic update was checked to
// equal.
//
//   command_step(now, accel_by_slot, limits, commands);   // what every vehicle is told
//   ... SUMO steps, or each vehicle = advance(vehicle, command, dt) ...
//   outcome = judge_step(before, after, rules, events);   // what happened, how it stands

#include <span>
#include <vector>

#include "config/config.hpp"
#include "core/kinematics.hpp"
#include "reward/events.hpp"
#include "reward/reward.hpp"

namespace rampmerge::reward {

// What one vehicle is told for the coming step.
struct Command {
  int slot = -1;
  double accel_mps2 = 0.0;  // the requested acceleration clipped to the limits (NaN reads as 0)
  double speed_mps = 0.0;   // the speed at the step's end: clip(v + a dt, 0, v_max)
  bool merges = false;      // a ramp vehicle whose front reaches the goal line in this step: it
                            // changes into the traffic lane in this same step

  bool operator==(const Command&) const = default;
};

// What vehicle v is told when it asks for acceleration a (m/s^2). Inline, like advance(): the
// oracle calls both millions of times per table.
inline Command command_for(const VehicleState& v, double accel_mps2, const Limits& limits) {
  Command c;
  c.slot = v.slot;
  c.accel_mps2 = clip_accel(accel_mps2, limits);
  c.speed_mps = next_speed(v.speed_mps, c.accel_mps2, limits);
  // the merge rule (docs/model.md §2): the front reaches the goal line within the step
  c.merges = v.lane == scenario::LaneGroup::kRamp &&
             reaches_goal(v.x_m, v.speed_mps, c.speed_mps, limits.dt_s);
  return c;
}

// The commands of one step, one per vehicle of `now` and in its order, from one requested
// acceleration per slot. `ego_limits`, when given, are the ego's own (an under-powered ego in
// test, test.ego_limits_mps2, or a training episode's drawn limits, sampling.ego_a_*_mps2;
// docs/model.md §5, "Variants"); every other vehicle has `limits`.
// Precondition: accel_by_slot covers every slot of `now`.
void command_step(const TrafficSnapshot& now, std::span<const double> accel_by_slot,
                  const Limits& limits, std::vector<Command>& out,
                  const Limits* ego_limits = nullptr);

// The vehicle at the step's end without SUMO: the ballistic update x' = x + (v + v') / 2 dt that
// SUMO follows under speed mode 0 (docs/model.md §2), and the lane change of a merging vehicle.
inline VehicleState advance(const VehicleState& v, const Command& c, double dt_s) {
  VehicleState n = v;
  if (c.merges) n.lane = scenario::LaneGroup::kTraffic;
  n.x_m = v.x_m + step_distance(v.speed_mps, c.speed_mps, dt_s);
  n.speed_mps = c.speed_mps;
  return n;
}

// What judges a step (docs/model.md §6).
struct StepRules {
  double dt_s = 0.1;
  double collision_tolerance_m = 1e-6;
  int max_steps = 300;

  bool operator==(const StepRules&) const = default;
};
StepRules step_rules(const config::SceneConfig& scene);

// The step's merges and collisions (into `events`) and how the episode stands after it.
Outcome judge_step(const TrafficSnapshot& before, const TrafficSnapshot& after,
                   const StepRules& rules, StepEvents& events);

}  // namespace rampmerge::reward
