#pragma once

#include <limits>

#include "config/config.hpp"
#include "scenario/snapshot.hpp"

namespace rampmerge::safety {

using scenario::TrafficSnapshot;
using scenario::VehicleState;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// RSS longitudinal parameters (Shalev-Shwartz et al. 2017; IEEE 2846-2022). Defaults are Intel
// ad-rss-lib's: response time rho, the rear car's worst acceleration during it, its least braking
// after it, and the front car's strongest braking.
struct RssParams {
  double rho_s = 1.0;
  double a_max_mps2 = 3.5;
  double b_min_mps2 = 4.0;
  double b_max_mps2 = 8.0;

  bool operator==(const RssParams&) const = default;
};

// The parameters a config's safety.rss_* keys give.
inline RssParams rss_params(const config::SafetyConfig& c) {
  return {c.rss_rho_s, c.rss_a_max_mps2, c.rss_b_min_mps2, c.rss_b_max_mps2};
}

// The RSS safe longitudinal distance from a rear car at v_rear to a front car at v_front:
//   [v_r rho + a_max rho^2 / 2 + (v_r + rho a_max)^2 / (2 b_min) - v_f^2 / (2 b_max)]+
double rss_safe_distance(double v_rear_mps, double v_front_mps, const RssParams& p);

// Time to collision of a rear car closing on a front car `gap_m` (bumper to bumper) ahead at
// constant speeds: 0 once the gap is closed (the bodies touch or overlap, whatever their speeds),
// else +inf if it is not closing.
double time_to_collision(double gap_m, double v_rear_mps, double v_front_mps);

// One vehicle's RSS state against its neighbours in the traffic lane: its leader (the nearest
// traffic-lane vehicle ahead by front bumper) and its follower (the nearest behind). Margins are
// the bumper gap minus the RSS safe distance (+inf without that neighbour).
struct RssCheck {
  double front_margin_m = kInf;  // to the leader, the vehicle as the rear car
  double rear_margin_m = kInf;   // from the follower, the vehicle as the front car
  double ttc_s = kInf;           // the smaller TTC of the two pairs
  int leader_slot = -1;
  int follower_slot = -1;

  double margin_m() const {
    return front_margin_m < rear_margin_m ? front_margin_m : rear_margin_m;
  }
  bool violated() const { return margin_m() < 0.0; }
};

// `self` against the traffic-lane vehicles of `snap` (self excluded, whatever its lane).
RssCheck check_in_traffic_lane(const TrafficSnapshot& snap, const VehicleState& self,
                               const RssParams& p);

// What an episode came to for safety, from the merge instant on (docs/model.md §8, "Safety").
struct EpisodeSafety {
  bool merged = false;             // the ego reached the traffic lane
  bool violated_at_merge = false;  // RSS violated in the snapshot right after the merge
  double margin_at_merge_m = kInf;
  double violation_time_s = 0.0;  // snapshots in violation from the merge on, times dt
  double min_margin_m = kInf;     // from the merge on
  double min_ttc_s = kInf;        // from the merge on

  bool operator==(const EpisodeSafety&) const = default;
};

// Folds one snapshot into `acc`: once the ego is in the traffic lane, the first such snapshot is
// the merge instant, and every one (the post-merge horizon's too) adds dt while in violation.
void observe_ego(const TrafficSnapshot& snap, int ego_slot, double dt_s, const RssParams& p,
                 EpisodeSafety& acc);

}  // namespace rampmerge::safety
