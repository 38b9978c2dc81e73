#pragma once

#include <array>
#include <span>
#include <string_view>
#include <vector>

#include "config/config.hpp"
#include "core/rng.hpp"
#include "scenario/snapshot.hpp"

namespace rampmerge::observation {

using config::SceneKind;
using scenario::TrafficSnapshot;
using scenario::VehicleState;

// The largest state vector (full-scene traffic, with the previous action).
inline constexpr int kMaxSize = 9;

// The range of one state variable (paper Table 1); values are clipped to it, then scaled.
struct VarRange {
  double lo;
  double hi;
};
inline constexpr VarRange kGapRange{-2.5, 30.0};         // m, bumper to bumper
inline constexpr VarRange kClosingRange{-10.0, 10.0};    // m/s, positive when closing
inline constexpr VarRange kGoalGapRange{-160.0, 150.0};  // m, distance to the goal line
inline constexpr VarRange kGoalSpeedRange{0.0, 40.0};    // m/s
inline constexpr VarRange kTivRange{0.0, 2.5};           // s
inline constexpr VarRange kTimeToGoalRange{0.0, 3.0};    // s
inline constexpr VarRange kOffsetRange{-30.0, 30.0};     // m, two-vehicle front-to-front offset
inline constexpr double kMissingGap_m = 100.0;  // a missing vehicle reads as this gap [paper]

// Sensor noise for one observation (docs/model.md §5, "Variants"): the standard deviations per
// feature group (config::ObservationConfig) and the engine the draws come from.
struct SensorNoise {
  const config::ObservationConfig& stds;
  Rng& rng;
};

// One vehicle's state vector: `raw` in physical units (unclipped; with sensor noise, as sensed),
// `scaled` clipped and mapped onto [-1, 1] for the networks.
struct Observation {
  std::array<float, kMaxSize> scaled{};
  std::array<double, kMaxSize> raw{};
  int size = 0;

  std::span<const float> values() const { return {scaled.data(), static_cast<size_t>(size)}; }
  bool operator==(const Observation&) const = default;
};

// State sizes per scene (paper Table 1): merge 4 / 6 / 7, traffic 5 / 5 / 8.
int merge_size(SceneKind kind);
int traffic_size(SceneKind kind);

// The state sizes the networks take under `config`: Table 1's for its scene, plus one where
// observation.include_previous_action appends the previous action.
int merge_size(const config::Config& config);
int traffic_size(const config::Config& config);

// Variable names, in vector order, for documentation and captures (Table 1's; the previous
// action, when appended, is kPreviousActionName).
std::vector<std::string_view> merge_names(SceneKind kind);
std::vector<std::string_view> traffic_names(SceneKind kind);
inline constexpr std::string_view kPreviousActionName = "previous_accel_mps2";

// The merge network's state for merge vehicle `self` (the ego or the front merge vehicle).
// Next-lane neighbours are the traffic-lane vehicles behind and ahead of its front; a missing one
// reads as gap 100 m and closing speed 0, which is also the full scene's placeholder when the front
// merge vehicle is ahead of every traffic vehicle. With `noise`, each variable of a noisy group
// gets one Gaussian draw added before it is clipped, in vector order; a group of std 0 draws
// nothing.
Observation observe_merge(SceneKind kind, const TrafficSnapshot& snap, const VehicleState& self,
                          const SensorNoise* noise = nullptr);

// The traffic network's state for traffic vehicle `self`; `noise` as for observe_merge (the
// proximity signs get none).
Observation observe_traffic(SceneKind kind, const TrafficSnapshot& snap, const VehicleState& self,
                            const SensorNoise* noise = nullptr);

// Appends the vehicle's previous action to `o` (observation.include_previous_action; docs/model.md
// §5, "Variants"): its applied acceleration of the previous step (0 at the first), clipped to the
// action bounds [limits.a_min_mps2, limits.a_max_mps2] and scaled onto [-1, 1] as the actor's
// output is mapped. Sensor noise never applies to it: a vehicle knows its own command.
void add_previous_action(Observation& o, double accel_mps2, const Limits& limits);

// Bumper gap to the vehicle ahead in self's own lane (m); no vehicle ahead reads as 100 m.
double gap_to_leader(const TrafficSnapshot& snap, const VehicleState& self);

// Time in between vehicles: gap_to_leader divided by self's speed (s). +inf at speed 0 with a
// positive gap.
double tiv_to_leader(const TrafficSnapshot& snap, const VehicleState& self);

// Maps v, clipped to r, onto [-1, 1].
inline float scale(double v, VarRange r) {
  const double c = v < r.lo ? r.lo : (v > r.hi ? r.hi : v);
  return static_cast<float>(2.0 * (c - r.lo) / (r.hi - r.lo) - 1.0);
}

}  // namespace rampmerge::observation
