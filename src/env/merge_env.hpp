#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "config/config.hpp"
#include "core/rng.hpp"
#include "observation/observation.hpp"
#include "reward/events.hpp"
#include "reward/reward.hpp"
#include "reward/step_rule.hpp"
#include "scenario/scenario.hpp"
#include "sumo/bridge.hpp"

namespace rampmerge::env {

using reward::Outcome;
using scenario::TrafficSnapshot;
using scenario::VehicleState;

// The taper-merge environment: SUMO in the loop through the bridge, observations, events,
// rewards and the episode-end rules. One step is 100 ms of SUMO time; every vehicle is commanded,
// except traffic of policy `sumo`, which SUMO's own drivers drive.
//
//   env.reset(scenario, seed);
//   while (!env.done()) { fill accel_by_slot from policies; env.step(accel_by_slot); }
class MergeEnv {
 public:
  // Throws: NetworkError if the network's ramp is shorter than the largest L the config asks for.
  MergeEnv(const config::Config& config, sumo::Bridge& bridge);

  MergeEnv(const MergeEnv&) = delete;
  MergeEnv& operator=(const MergeEnv&) = delete;

  // Starts an episode: removes the last one's vehicles (one empty SUMO step), places this one's,
  // and seeds the episode RNG (random policies and stream regeneration draw from it). In
  // training with sampling.ego_a_min_mps2 / ego_a_max_mps2 it draws the ego's limits from an
  // engine seeded by derive_seed(seed, "ego_limits").
  void reset(const scenario::Scenario& scenario, uint64_t seed);

  // Applies one acceleration per slot (entries of absent and SUMO-driven vehicles are ignored;
  // values are clipped to the action bounds, NaN reads as 0), steps SUMO and evaluates the step.
  // Precondition: !done() and accel_by_slot.size() >= num_slots().
  void step(std::span<const double> accel_by_slot);

  // The state after the last step (or the start state after reset), and the one before it.
  const TrafficSnapshot& snapshot() const { return now_; }
  const TrafficSnapshot& previous() const { return before_; }

  // The observation of a present vehicle, merge or traffic by its role. With sensor noise
  // (observation.noise_*; in test only if observation.noise_in_test) the draws come from an engine
  // seeded by the episode seed, the step and the slot, so the same reading repeats when asked
  // again and the same seed gives the same noise. With observation.include_previous_action for
  // its network, the state ends in applied_accel(slot) of the last step (0 after reset).
  observation::Observation observe(const VehicleState& v) const;

  // Whether the environment runs the standard test rather than training (the default): in test
  // the ego's acceleration is clipped to test.ego_limits_mps2 when set, and the sensor noise
  // applies only if observation.noise_in_test; in training each reset draws the ego's limits
  // when sampling.ego_a_min_mps2 / ego_a_max_mps2 are set. Set it before reset.
  void set_in_test(bool in_test) { in_test_ = in_test; }
  bool in_test() const { return in_test_; }
  // The ego's own limits where they differ from the scene's, else nullptr: in test
  // test.ego_limits_mps2, in training this episode's draw (docs/model.md §5, "Variants"). The step
  // rule clips the ego's command to them, and a capture records them.
  const Limits* ego_limits() const {
    const std::optional<Limits>& l = in_test_ ? test_limits_ : drawn_limits_;
    return l ? &*l : nullptr;
  }

  // The events, outcome and rewards of the last step.
  const reward::StepEvents& events() const { return events_; }
  Outcome outcome() const { return outcome_; }
  bool done() const { return outcome_ != Outcome::kRunning && post_left_ == 0; }

  // The post-merge horizon (test.post_merge_s; docs/model.md §8, "Safety"): once the ego has
  // merged, the episode runs on `steps` more steps with every controller still acting; the
  // outcome stays a success. A collision ends the horizon early; one involving a merge vehicle
  // is a post-merge collision. 0 (the default) ends the episode at the merge, as the paper.
  void set_post_merge_steps(int steps) { post_merge_steps_ = steps; }
  // Whether the ego has merged and the episode runs on in its post-merge horizon.
  bool in_post_merge() const { return post_left_ > 0; }
  bool post_merge_collision() const { return post_collision_; }
  reward::RewardTerms reward(int slot) const;

  // The clipped acceleration slot applied in the last step (0 if it did not act); the ego's is
  // clipped to ego_limits() when set. For SUMO-driven traffic (policy `sumo`), which takes no
  // command, the speed change SUMO gave it over the step, per dt.
  double applied_accel(int slot) const {
    return slot < int(applied_.size()) ? applied_[slot] : 0.0;
  }

  // Slots used so far this episode (the stream adds slots as it regenerates), and their specs.
  int num_slots() const { return static_cast<int>(specs_.size()); }
  const scenario::VehicleSpec& spec(int slot) const { return specs_[slot]; }
  const scenario::Scenario& scenario() const { return scenario_; }
  int steps() const { return now_.step; }
  static constexpr int kEgoSlot = 0;

  // The episode RNG of the traffic: random traffic policies and stream regeneration draw from it.
  Rng& rng() { return rng_; }
  // The merge controllers' own RNG (a random ego), seeded apart from the traffic's, so that what
  // the random traffic does never depends on the merge controller (the per-episode bound of the
  // standard test replays the traffic's draws).
  Rng& merge_rng() { return merge_rng_; }
  // The seed reset() gave the episode.
  uint64_t seed() const { return seed_; }

  const config::Config& config() const { return config_; }
  sumo::Bridge& bridge() { return bridge_; }

  // Whether the front merge vehicle (full scene) has merged, and when it collided (if it did).
  bool front_merged() const { return front_merged_; }

 private:
  void regenerate_stream();

  const config::Config& config_;
  sumo::Bridge& bridge_;
  scenario::Scenario scenario_;
  std::vector<scenario::VehicleSpec> specs_;
  TrafficSnapshot before_;
  TrafficSnapshot now_;
  reward::StepEvents events_;
  Outcome outcome_ = Outcome::kRunning;
  std::vector<double> applied_;
  std::optional<Limits> test_limits_;      // test.ego_limits_mps2, when set
  std::optional<Limits> drawn_limits_;     // this training episode's, with sampling.ego_a_*
  std::vector<reward::Command> commands_;  // of the last step
  reward::StepRules rules_;
  Rng rng_;
  Rng merge_rng_;
  uint64_t seed_ = 0;
  bool front_merged_ = false;
  int post_merge_steps_ = 0;
  int post_left_ = 0;  // steps left in the post-merge horizon
  bool post_collision_ = false;
  bool in_test_ = false;
};

}  // namespace rampmerge::env
