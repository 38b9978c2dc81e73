#include "reward/step_rule.hpp"

#include "core/assert.hpp"

namespace rampmerge::reward {

using scenario::LaneGroup;
using scenario::Role;

void command_step(const TrafficSnapshot& now, std::span<const double> accel_by_slot,
                  const Limits& limits, std::vector<Command>& out, const Limits* ego_limits) {
  out.clear();
  for (const VehicleState& v : now.vehicles) {
    RM_ASSERT(v.slot >= 0 && size_t(v.slot) < accel_by_slot.size(),
              "command_step: one acceleration per slot");
    const Limits& lim = ego_limits != nullptr && v.role == Role::kEgo ? *ego_limits : limits;
    out.push_back(command_for(v, accel_by_slot[size_t(v.slot)], lim));
  }
}

StepRules step_rules(const config::SceneConfig& scene) {
  return {scene.limits.dt_s, scene.collision_tolerance_m, scene.max_steps};
}

Outcome judge_step(const TrafficSnapshot& before, const TrafficSnapshot& after,
                   const StepRules& rules, StepEvents& events) {
  detect_events(before, after, rules.dt_s, rules.collision_tolerance_m, events);
  return step_outcome(events, after, after.step, rules.max_steps);
}

}  // namespace rampmerge::reward
