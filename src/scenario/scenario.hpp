#pragma once

#include <optional>
#include <vector>

#include "config/config.hpp"
#include "core/rng.hpp"
#include "scenario/snapshot.hpp"

namespace rampmerge::scenario {

using config::Range;
using config::SceneKind;
using config::TrafficPolicy;

// One vehicle to place at episode start.
struct VehicleSpec {
  Role role = Role::kTraffic;
  LaneGroup lane = LaneGroup::kTraffic;
  double x_m = 0.0;  // front bumper, relative to the goal line
  double speed_mps = 25.0;
  double length_m = 5.0;
  TrafficPolicy policy = TrafficPolicy::kConstant;  // traffic only
  double tiv_threshold_s = 0.8;                     // traffic only: constant-policy threshold

  bool operator==(const VehicleSpec&) const = default;
};

// Whether SUMO's own drivers drive the vehicle (traffic of policy `sumo`): the bridge commands it
// never, and no policy of ours acts for it (docs/model.md §4).
inline bool sumo_driven(const VehicleSpec& spec) {
  return spec.role == Role::kTraffic && spec.policy == TrafficPolicy::kSumo;
}

// How the full scene's stream regenerates: a new vehicle enters upstream whenever the rearmost
// one has moved a spacing beyond the insertion line.
struct StreamSpec {
  bool regenerate = false;
  double gap_m = 0.0;
  double insert_x_m = 0.0;  // new vehicles enter no further upstream than this
  Range length_m{5.0, 5.0};
  Range tiv_threshold_s{0.8, 0.8};
  std::vector<TrafficPolicy> policies{TrafficPolicy::kConstant};  // drawn uniformly per vehicle

  bool operator==(const StreamSpec&) const = default;
};

// One episode's setup: immutable once built. Vehicles are in slot order: the ego is slot 0, the
// full scene's front merge vehicle (if it fits on the ramp) slot 1, then traffic upstream first.
struct Scenario {
  SceneKind kind = SceneKind::kThreeVehicle;
  double ramp_length_m = 0.0;   // L: the ego's front starts L before the goal
  double differential_m = 0.0;  // d = x_ego - x_ref
  double gap_m = 0.0;           // bumper-to-bumper traffic gap
  std::vector<VehicleSpec> vehicles;
  StreamSpec stream;

  // Whether a vehicle of the episode is or may become SUMO-driven (the stream's new ones too).
  bool has_sumo_traffic() const {
    for (const VehicleSpec& v : vehicles) {
      if (sumo_driven(v)) return true;
    }
    for (TrafficPolicy p : stream.policies) {
      if (stream.regenerate && p == TrafficPolicy::kSumo) return true;
    }
    return false;
  }

  bool operator==(const Scenario&) const = default;
};

// One cell of the standard test grid.
struct GridCell {
  double gap_m = 0.0;
  double ramp_length_m = 0.0;
  double differential_m = 0.0;
  double speed_mps = 25.0;  // every vehicle's initial speed (test.speeds_mps)

  bool operator==(const GridCell&) const = default;
};

// The draws that make a scenario's vehicles; degenerate ranges give fixed values.
struct VehicleDraws {
  Range speed_mps{25.0, 25.0};
  std::optional<Range> traffic_speed_mps;  // the traffic vehicles' speeds (none: speed_mps)
  Range traffic_length_m{5.0, 5.0};
  double merge_length_m = 5.0;
  Range tiv_threshold_s{0.8, 0.8};
  std::vector<TrafficPolicy> policies{TrafficPolicy::kConstant};
  // a test mix: traffic vehicle k places ahead of the reference vehicle drives mix->at(k), and the
  // full scene's stream draws from the mix's names (config::TrafficMix); none: draw from policies
  std::optional<config::TrafficMix> mix;
};

// Builds the scene of docs/model.md §3 for ramp length L, differential d, traffic gap and (full
// scene) front-merge gap, drawing speeds, lengths, TIV thresholds and policies from `draws`.
Scenario build_scenario(SceneKind kind, double ramp_length_m, double differential_m, double gap_m,
                        double front_merge_gap_m, double stream_extent_m, const VehicleDraws& draws,
                        Rng& rng);

// A training scenario, sampled as docs/model.md §7 says (simulate uses the same).
Scenario sample_training_scenario(const config::Config& config, Rng& rng);

// The ego's acceleration limits in one training episode with sampling.ego_a_min_mps2 /
// ego_a_max_mps2 (domain randomization; docs/model.md §5, "Variants"): a_min ~ U[ego_a_min_mps2],
// then a_max ~ U[ego_a_max_mps2]; a limit whose key is off is the scene's and draws nothing, and
// dt and v_max are the scene's. MergeEnv seeds `rng` from the episode seed.
Limits sample_ego_limits(const config::Config& config, Rng& rng);

// A standard-test scenario: the cell's speed, the test's length and TIV threshold; every traffic
// vehicle uses `policy` (docs/model.md §8).
Scenario test_scenario(const config::Config& config, const GridCell& cell, TrafficPolicy policy);

// The same with mixed traffic: the traffic vehicles take the mix's policies in turn
// (config::TrafficMix).
Scenario test_scenario(const config::Config& config, const GridCell& cell,
                       const config::TrafficMix& mix);

// The grid of the standard test: speed-major (test.speeds_mps order), then gap, ramp length and
// differential, so that a one-speed grid is the paper's grid, cell for cell.
std::vector<GridCell> test_grid(const config::TestConfig& test);

// The stretch of x the traffic path must hold at episode start: the rearmost and frontmost
// traffic vehicle (front bumper) over every scenario the config can ask for, training's sampling
// ranges at their ends and every cell of the standard test, with the key family deciding each
// end ("sampling" or "test"). Pure. In the full scene the stream covers L + scene.stream_extent_m
// on both sides of the reference vehicle, so this is what a network must hold for it.
struct TrafficSpan {
  double lo_m = 0.0;
  double hi_m = 0.0;
  const char* lo_from = "sampling";
  const char* hi_from = "sampling";
};
TrafficSpan traffic_span_needed(const config::Config& config);

// A spec for a new stream vehicle entering at x (full scene).
VehicleSpec stream_vehicle(const StreamSpec& stream, double x_m, double speed_mps, Rng& rng);

// The stream's regeneration rule: once the spot a spacing (its length + gap) behind the rearmost
// traffic vehicle has moved past the insertion line, a new vehicle enters there at that vehicle's
// speed. nullopt while the spot is still upstream of the line (or there is no traffic).
std::optional<VehicleSpec> next_stream_vehicle(const StreamSpec& stream,
                                               const TrafficSnapshot& snap, Rng& rng);

}  // namespace rampmerge::scenario
