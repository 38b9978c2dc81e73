#pragma once

#include <cstdint>
#include <vector>

#include "config/config.hpp"
#include "core/rng.hpp"
#include "ideal/plan.hpp"
#include "policy/policy.hpp"
#include "reward/events.hpp"
#include "reward/reward.hpp"
#include "reward/step_rule.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::ideal {

using reward::Outcome;
using scenario::TrafficSnapshot;
using scenario::VehicleState;

// How one vehicle picks its acceleration in the oracle's world.
struct Driver {
  enum class Kind : uint8_t {
    kPlan,          // an open-loop plan
    kConstantRule,  // the test's traffic `constant` policy (policy::TivConstant itself)
    kRandom,      // the test's traffic `random` policy: a ~ U[a_min, a_max] from the episode's RNG
    kSpecPolicy,  // the rule its scenario spec names: kConstantRule or kRandom (mixed traffic)
  };
  Kind kind = Kind::kConstantRule;
  Plan plan;

  static Driver follow(const Plan& p) { return {Kind::kPlan, p}; }
  static Driver constant_rule() { return {Kind::kConstantRule, {}}; }
  static Driver random() { return {Kind::kRandom, {}}; }
  static Driver spec_policy() { return {Kind::kSpecPolicy, {}}; }
  static Driver fixed(double a_mps2) { return follow(Plan::constant(a_mps2)); }
  bool operator==(const Driver&) const = default;
};

// For every vehicle of `snap` (in its order), whether the traffic `constant` policy brakes: its TIV
// to the vehicle ahead in its own lane (observation::tiv_to_leader) is below its spec's threshold.
// The same rule as policy::TivConstant, for all vehicles at once in O(n log n) instead of O(n^2);
// the oracle uses it for the full scene's long streams (tests check it against TivConstant).
void constant_rule_brakes(const TrafficSnapshot& snap,
                          const std::vector<scenario::VehicleSpec>& specs,
                          std::vector<char>& brakes);

// The drivers of one episode: one per scenario slot (the ego's entry is ignored when the ego is
// left out), and the driver of every vehicle the full scene's stream inserts later.
//
// Random drivers draw from one RNG seeded with `seed`, one uniform per random vehicle and step in
// snapshot order, as EpisodeRunner draws policy::UniformRandom from MergeEnv's RNG reset with the
// episode seed. With a merge controller that draws nothing (a network without noise, a plan) the
// SUMO episode and the rollout see the same traffic accelerations, whatever the ego does.
//
// `reseeds` (by step, ascending): before the draws of that step the RNG is seeded anew, so the
// episode's own traffic runs up to there and one possible future after (Oracle::replan_episode).
struct Reseed {
  int step = 0;
  uint64_t seed = 0;
  bool operator==(const Reseed&) const = default;
};
struct Drivers {
  std::vector<Driver> by_slot;
  Driver stream = Driver::constant_rule();
  uint64_t seed = 0;
  std::vector<Reseed> reseeds;
};

// The oracle's world: the same discrete-time step as MergeEnv::step, with SUMO replaced by the
// closed-form ballistic update it was checked against (docs/model.md §2). Per step: every present
// vehicle picks a (clipped), v' = next_speed, x' = x + step_distance; a ramp vehicle that
// reaches_goal moves to the traffic lane; reward::detect_events and reward::step_outcome judge
// the step; a running full-scene episode regenerates its stream exactly as MergeEnv does.
//
// With `include_ego = false` the ego (slot 0) is left out: the rest of the scene does not depend
// on the ego while the ego is on the ramp (no rule reads a ramp vehicle but the ego itself), so
// this "background" is shared by every ego plan (see Oracle).
class Rollout {
 public:
  Rollout(const config::Config& config, const scenario::Scenario& scenario, Drivers drivers,
          bool include_ego = true);

  // One step. Precondition: !done().
  void step();

  const TrafficSnapshot& snapshot() const { return now_; }
  const TrafficSnapshot& previous() const { return before_; }
  const reward::StepEvents& events() const { return events_; }
  Outcome outcome() const { return outcome_; }
  bool done() const { return outcome_ != Outcome::kRunning; }
  int steps() const { return now_.step; }
  const scenario::VehicleSpec& spec(int slot) const { return specs_[size_t(slot)]; }
  int num_slots() const { return static_cast<int>(specs_.size()); }

 private:
  const Driver& driver_of(int slot) const;
  void regenerate_stream();

  const config::Config& config_;
  scenario::Scenario scenario_;
  std::vector<scenario::VehicleSpec> specs_;
  std::vector<Driver> drivers_;
  Driver stream_driver_;
  policy::TivConstant constant_rule_;
  reward::StepRules rules_;
  observation::Observation no_obs_;  // TivConstant reads the snapshot, not the state vector
  Rng rng_;                          // random drivers' draws (test scenarios' streams draw nothing)
  std::vector<Reseed> reseeds_;
  size_t next_reseed_ = 0;
  TrafficSnapshot before_;
  TrafficSnapshot now_;
  std::vector<double> accel_;  // by slot
  std::vector<reward::Command> commands_;
  std::vector<char> brakes_;
  reward::StepEvents events_;
  Outcome outcome_ = Outcome::kRunning;
};

// Runs a whole episode in the oracle's world and returns how it ended and after how many steps.
struct RolloutResult {
  Outcome outcome = Outcome::kRunning;
  int steps = 0;
  std::vector<TrafficSnapshot> trace;  // every snapshot, start first (only if asked for)
};
RolloutResult run_episode(const config::Config& config, const scenario::Scenario& scenario,
                          const Drivers& drivers, bool keep_trace = false);

}  // namespace rampmerge::ideal
