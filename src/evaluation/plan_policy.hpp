#pragma once

#include <optional>
#include <string>

#include "ideal/plan.hpp"
#include "policy/policy.hpp"

namespace rampmerge::evaluation {

// The `ideal` ego: plays the oracle's plans open loop, by episode step: `ego` for the ego and
// `front_merge` for the full scene's front merge vehicle (both are driven by the merge
// controller). Set the cell's plans before each episode.
class PlanPolicy final : public policy::Policy {
 public:
  void set(const ideal::Plan& ego, const std::optional<ideal::Plan>& front_merge) {
    ego_ = ego;
    front_ = front_merge.value_or(ego);
  }
  double act(const policy::PolicyInput& in, Rng&) override {
    return (in.self.role == scenario::Role::kFrontMerge ? front_ : ego_).accel(in.step);
  }
  std::string name() const override { return "ideal"; }

 private:
  ideal::Plan ego_;
  ideal::Plan front_;
};

}  // namespace rampmerge::evaluation
