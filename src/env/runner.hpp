#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "env/merge_env.hpp"
#include "policy/policy.hpp"
#include "safety/rss.hpp"

namespace rampmerge::env {

// The controllers of an episode: one for the merge vehicles (ego and front merge vehicle share
// the merge network), one per traffic policy kind. A null entry is a kind that cannot be run;
// `sumo` needs none (SUMO's own drivers drive it).
struct Controllers {
  policy::Policy* merge = nullptr;
  std::array<policy::Policy*, config::kTrafficPolicyNames.size()> traffic{};  // by TrafficPolicy

  policy::Policy* for_traffic(config::TrafficPolicy p) const {
    return traffic[static_cast<size_t>(p)];
  }
};

// What one episode came to.
// Everything but the safety figures is counted up to the step that decides the outcome (the merge),
// so that a post-merge horizon changes none of them.
struct EpisodeStats {
  Outcome outcome = Outcome::kRunning;
  int steps = 0;
  double ego_return = 0.0;      // paper units
  double traffic_return = 0.0;  // summed over traffic vehicles, paper units
  int ego_accel_steps = 0;      // steps with a > 0
  int ego_decel_steps = 0;      // steps with a < 0
  double ego_accel_sum = 0.0;   // sum of a over accel steps (m/s^2)
  double ego_decel_sum = 0.0;   // sum of a over decel steps (m/s^2, negative)
  bool front_merged = false;    // full scene: the front merge vehicle merged
  bool front_collision =
      false;  // full scene: a merge collision of the front merge vehicle, without the ego
  bool post_merge_collision = false;  // a merge vehicle's collision in the post-merge horizon
  safety::EpisodeSafety safety;       // RSS and TTC from the ego's merge on

  bool operator==(const EpisodeStats&) const = default;
};

// Watches an episode step by step (captures, GUI replay).
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void on_reset(const MergeEnv&) {}
  // Called after each step with the accelerations the policies asked for.
  virtual void on_step(const MergeEnv&, std::span<const double> accel_by_slot) {
    (void)accel_by_slot;
  }
};

// Runs whole episodes with fixed controllers (no learning). Holds its buffers across episodes.
class EpisodeRunner {
 public:
  // Throws: ConfigError if a traffic vehicle's policy has no controller; SumoError naming the
  // episode's cell (ramp length, differential, gap) and seed besides the call and the vehicle.
  EpisodeStats run(MergeEnv& env, const scenario::Scenario& scenario, uint64_t seed,
                   const Controllers& controllers, StepObserver* observer = nullptr);

  // Whether run() measures the safety figures (EpisodeStats::safety) [on]; off only to time what
  // they cost (bench/safety).
  void set_safety(bool on) { safety_ = on; }

 private:
  EpisodeStats run_episode(MergeEnv& env, const scenario::Scenario& scenario, uint64_t seed,
                           const Controllers& controllers, StepObserver* observer);

  std::vector<double> accel_;
  bool safety_ = true;
};

}  // namespace rampmerge::env
