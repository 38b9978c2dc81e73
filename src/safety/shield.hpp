#pragma once

#include <cstdint>
#include <optional>

#include "core/kinematics.hpp"
#include "policy/policy.hpp"
#include "safety/rss.hpp"

namespace rampmerge::safety {

// The RSS margin (safety/rss.hpp) a merge vehicle on the ramp would have at its merge if it held
// acceleration a from now on and every traffic-lane vehicle kept its speed: the vehicle is
// advanced step by step as SUMO does until its front reaches the goal line, the traffic to the
// same instant. nullopt if it would not reach the goal within `steps_left` steps.
std::optional<double> predicted_merge_margin(const TrafficSnapshot& snap, const VehicleState& self,
                                             double a_mps2, const Limits& lim, int steps_left,
                                             const RssParams& p);

// A runtime safety filter in front of a merge controller (in the sense of Alshiekh et al. 2018):
// while the vehicle is on the ramp, if the controller's action is predicted to merge in RSS
// violation, it is replaced by the action of a grid over [a_min, a_max] that is predicted to
// merge RSS-safe and is closest to the controller's (the least intervention). If none is, the
// fallback decides: keep the controller's action, or take the grid's least violating action
// (when it beats the controller's). Traffic vehicles and merged vehicles pass through unchanged.
class RssShield final : public policy::Policy {
 public:
  // `inner` is not owned and outlives the shield. `max_steps` is the episode's step limit.
  RssShield(policy::Policy& inner, const Limits& lim, int max_steps, const RssParams& p,
            config::ShieldFallback fallback = config::ShieldFallback::kKeep, int grid_points = 19);

  double act(const policy::PolicyInput& in, Rng& rng) override;
  std::string name() const override { return inner_.name() + "+rss_shield"; }

  // Steps in which the shield replaced the controller's action, since construction.
  int64_t interventions() const { return interventions_; }

 private:
  policy::Policy& inner_;
  Limits lim_;
  int max_steps_;
  RssParams params_;
  config::ShieldFallback fallback_;
  int grid_points_;
  int64_t interventions_ = 0;
};

}  // namespace rampmerge::safety
