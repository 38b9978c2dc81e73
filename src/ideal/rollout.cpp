#include "ideal/rollout.hpp"

#include <algorithm>
#include <limits>

#include "core/assert.hpp"
#include "core/kinematics.hpp"

namespace rampmerge::ideal {

using scenario::LaneGroup;
using scenario::Role;

namespace {
constexpr size_t kBatchFrom = 8;  // vehicles; below this TivConstant's O(n) per vehicle is cheaper
}  // namespace

Rollout::Rollout(const config::Config& config, const scenario::Scenario& scenario, Drivers drivers,
                 bool include_ego)
    : config_(config),
      scenario_(scenario),
      specs_(scenario.vehicles),
      drivers_(std::move(drivers.by_slot)),
      stream_driver_(drivers.stream),
      constant_rule_(config.scene.limits),
      rules_(reward::step_rules(config.scene)),
      rng_(drivers.seed),
      reseeds_(std::move(drivers.reseeds)) {
  RM_ASSERT(drivers_.size() == specs_.size(), "one driver per scenario slot");
  // the start state, in slot order, as the bridge reads it after inserting every vehicle
  for (int slot = 0; slot < int(specs_.size()); ++slot) {
    const auto& s = specs_[size_t(slot)];
    if (slot == 0 && !include_ego) continue;
    now_.vehicles.push_back({slot, s.role, s.lane, s.x_m, s.speed_mps, s.length_m});
  }
  now_.step = 0;
  before_ = now_;
}

const Driver& Rollout::driver_of(int slot) const {
  return size_t(slot) < drivers_.size() ? drivers_[size_t(slot)] : stream_driver_;
}

void constant_rule_brakes(const TrafficSnapshot& snap,
                          const std::vector<scenario::VehicleSpec>& specs,
                          std::vector<char>& brakes) {
  const auto& vs = snap.vehicles;
  brakes.assign(vs.size(), 0);
  std::vector<size_t> order;
  for (LaneGroup lane : {LaneGroup::kRamp, LaneGroup::kTraffic}) {
    // the lane's vehicles by front position; equal fronts in snapshot order, as tiv_to_leader
    // keeps the first of equally near leaders
    order.clear();
    for (size_t i = 0; i < vs.size(); ++i) {
      if (vs[i].lane == lane) order.push_back(i);
    }
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return vs[a].x_m != vs[b].x_m ? vs[a].x_m < vs[b].x_m : a < b;
    });
    // walk from the front: the leader is the first vehicle of the next group of equal fronts
    size_t group_start = order.size();  // start (in `order`) of the group ahead of the current one
    size_t k = order.size();
    while (k > 0) {
      size_t g = k - 1;  // find the current group [g, k)
      while (g > 0 && vs[order[g - 1]].x_m == vs[order[k - 1]].x_m) --g;
      const VehicleState* lead = group_start < order.size() ? &vs[order[group_start]] : nullptr;
      for (size_t m = g; m < k; ++m) {
        const VehicleState& self = vs[order[m]];
        const double gap =
            lead ? lead->x_m - lead->length_m - self.x_m : observation::kMissingGap_m;
        brakes[order[m]] =
            policy::tiv_rule_brakes(gap, self.speed_mps, specs[size_t(self.slot)].tiv_threshold_s);
      }
      group_start = g;
      k = g;
    }
  }
}

void Rollout::step() {
  RM_ASSERT(!done(), "step after the episode ended");
  const Limits& lim = config_.scene.limits;

  // every vehicle decides from the same snapshot, then all move (MergeEnv::step); the constant
  // rule is TivConstant itself in small scenes, its batch form in long streams
  while (next_reseed_ < reseeds_.size() && reseeds_[next_reseed_].step <= now_.step) {
    rng_.seed(reseeds_[next_reseed_].seed);
    ++next_reseed_;
  }
  const size_t n = now_.vehicles.size();
  accel_.assign(size_t(num_slots()), 0.0);
  const bool batch = n > kBatchFrom;
  if (batch) constant_rule_brakes(now_, specs_, brakes_);
  for (size_t i = 0; i < n; ++i) {
    const VehicleState& v = now_.vehicles[i];
    const Driver& d = driver_of(v.slot);
    Driver::Kind kind = d.kind;
    if (kind == Driver::Kind::kSpecPolicy) {
      const config::TrafficPolicy p = specs_[size_t(v.slot)].policy;
      RM_ASSERT(p != config::TrafficPolicy::kReactive, "reactive traffic in the oracle's world");
      kind =
          p == config::TrafficPolicy::kRandom ? Driver::Kind::kRandom : Driver::Kind::kConstantRule;
    }
    double& a = accel_[size_t(v.slot)];
    if (kind == Driver::Kind::kPlan) {
      a = d.plan.accel(now_.step);
    } else if (kind == Driver::Kind::kRandom) {
      a = policy::random_accel(rng_, lim);
    } else if (batch) {
      a = brakes_[i] ? lim.a_min_mps2 : 0.0;
    } else {
      a = constant_rule_.act({no_obs_, now_, v, specs_[size_t(v.slot)], now_.step}, rng_);
    }
  }
  // the step rule's commands, the ballistic update SUMO follows, the step rule's judgement
  reward::command_step(now_, accel_, lim, commands_);
  std::swap(before_, now_);
  now_.vehicles.resize(before_.vehicles.size());
  for (size_t i = 0; i < before_.vehicles.size(); ++i) {
    now_.vehicles[i] = reward::advance(before_.vehicles[i], commands_[i], lim.dt_s);
  }
  now_.step = before_.step + 1;
  outcome_ = reward::judge_step(before_, now_, rules_, events_);
  if (!done() && scenario_.stream.regenerate) regenerate_stream();
}

void Rollout::regenerate_stream() {
  // the same rule as MergeEnv's
  const auto next = scenario::next_stream_vehicle(scenario_.stream, now_, rng_);
  if (!next) return;
  const scenario::VehicleSpec& spec = *next;
  const int slot = static_cast<int>(specs_.size());
  specs_.push_back(spec);
  now_.vehicles.push_back({slot, spec.role, spec.lane, spec.x_m, spec.speed_mps, spec.length_m});
}

RolloutResult run_episode(const config::Config& config, const scenario::Scenario& scenario,
                          const Drivers& drivers, bool keep_trace) {
  Rollout r(config, scenario, drivers, true);
  RolloutResult out;
  if (keep_trace) out.trace.push_back(r.snapshot());
  while (!r.done()) {
    r.step();
    if (keep_trace) out.trace.push_back(r.snapshot());
  }
  out.outcome = r.outcome();
  out.steps = r.steps();
  return out;
}

}  // namespace rampmerge::ideal
