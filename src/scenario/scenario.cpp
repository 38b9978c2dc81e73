#include "scenario/scenario.hpp"

#include <algorithm>
#include <limits>

#include "core/assert.hpp"

namespace rampmerge::scenario {
namespace {

double draw(const Range& r, Rng& rng) { return r.lo == r.hi ? r.lo : uniform(rng, r.lo, r.hi); }

TrafficPolicy draw_policy(const std::vector<TrafficPolicy>& ps, Rng& rng) {
  RM_ASSERT(!ps.empty(), "no traffic policy to draw from");
  return ps.size() == 1 ? ps.front() : ps[uniform_index(rng, ps.size())];
}

// A traffic vehicle `k` places ahead of the reference vehicle (k < 0: behind it).
VehicleSpec traffic(double x, const VehicleDraws& d, double length, int64_t k, Rng& rng) {
  VehicleSpec v;
  v.role = Role::kTraffic;
  v.lane = LaneGroup::kTraffic;
  v.x_m = x;
  v.length_m = length;
  v.speed_mps = draw(d.traffic_speed_mps.value_or(d.speed_mps), rng);
  v.policy = d.mix ? d.mix->at(k) : draw_policy(d.policies, rng);
  v.tiv_threshold_s = draw(d.tiv_threshold_s, rng);
  return v;
}

}  // namespace

Scenario build_scenario(SceneKind kind, double ramp_length_m, double differential_m, double gap_m,
                        double front_merge_gap_m, double stream_extent_m, const VehicleDraws& draws,
                        Rng& rng) {
  Scenario s;
  s.kind = kind;
  s.ramp_length_m = ramp_length_m;
  s.differential_m = differential_m;
  s.gap_m = gap_m;

  // the ego: front L before the goal
  VehicleSpec ego;
  ego.role = Role::kEgo;
  ego.lane = LaneGroup::kRamp;
  ego.x_m = -ramp_length_m;
  ego.length_m = draws.merge_length_m;
  ego.speed_mps = draw(draws.speed_mps, rng);
  s.vehicles.push_back(ego);

  // the reference traffic vehicle: d = x_ego - x_ref
  const double x_ref = ego.x_m - differential_m;

  switch (kind) {
    case SceneKind::kTwoVehicle: {
      s.vehicles.push_back(traffic(x_ref, draws, draw(draws.traffic_length_m, rng), 0, rng));
      break;
    }
    case SceneKind::kThreeVehicle: {
      // rear R is the reference; front F's rear bumper is `gap` ahead of R's front bumper
      const VehicleSpec rear = traffic(x_ref, draws, draw(draws.traffic_length_m, rng), 0, rng);
      const double front_len = draw(draws.traffic_length_m, rng);
      const VehicleSpec front = traffic(x_ref + gap_m + front_len, draws, front_len, 1, rng);
      s.vehicles.push_back(rear);
      s.vehicles.push_back(front);
      break;
    }
    case SceneKind::kFullScene: {
      // the front merge vehicle, `front_merge_gap` bumper to bumper ahead of the ego; on a ramp
      // too short to hold it before the goal it has already merged and is left out
      VehicleSpec front = ego;
      front.role = Role::kFrontMerge;
      front.x_m = ego.x_m + front_merge_gap_m + draws.merge_length_m;
      front.speed_mps = draw(draws.speed_mps, rng);
      if (front.x_m < 0.0) s.vehicles.push_back(front);

      // the stream: spaced length + gap front to front, covering L + extent on both sides
      const double reach = ramp_length_m + stream_extent_m;
      std::vector<VehicleSpec> stream;
      stream.push_back(traffic(x_ref, draws, draw(draws.traffic_length_m, rng), 0, rng));
      while (stream.back().x_m < x_ref + reach) {
        const double len = draw(draws.traffic_length_m, rng);
        stream.push_back(
            traffic(stream.back().x_m + gap_m + len, draws, len, int64_t(stream.size()), rng));
      }
      std::vector<VehicleSpec> behind;
      double x = x_ref;
      double len_ahead = stream.front().length_m;
      while (x > x_ref - reach) {
        x -= len_ahead + gap_m;
        behind.push_back(
            traffic(x, draws, draw(draws.traffic_length_m, rng), -1 - int64_t(behind.size()), rng));
        len_ahead = behind.back().length_m;
      }
      // traffic slots run upstream first
      for (auto it = behind.rbegin(); it != behind.rend(); ++it) s.vehicles.push_back(*it);
      for (const auto& v : stream) s.vehicles.push_back(v);

      s.stream.regenerate = true;
      s.stream.gap_m = gap_m;
      s.stream.insert_x_m = behind.empty() ? x_ref : behind.back().x_m;
      s.stream.length_m = draws.traffic_length_m;
      s.stream.tiv_threshold_s = draws.tiv_threshold_s;
      s.stream.policies = draws.mix ? draws.mix->policies : draws.policies;
      break;
    }
  }
  return s;
}

Scenario sample_training_scenario(const config::Config& c, Rng& rng) {
  const auto& sm = c.sampling;
  const double L = draw(sm.ramp_length_m, rng);
  const double d = draw(sm.differential_m, rng);
  const double gap = draw(sm.gap_m, rng);
  const double fm_gap = draw(sm.front_merge_gap_m, rng);
  VehicleDraws draws;
  draws.speed_mps = sm.speed_mps;
  if (sm.shared_traffic_speed) {  // (drawn only then: the default's draws stay as they were)
    const double v = draw(sm.speed_mps, rng);
    draws.traffic_speed_mps = Range{v, v};
  }
  draws.traffic_length_m = sm.traffic_length_m;
  draws.merge_length_m = sm.merge_length_m;
  draws.tiv_threshold_s = sm.tiv_threshold_s;
  draws.policies = sm.traffic_policies;
  // (drawn only when on, so the default's draws stay as they were)
  if (sm.shared_policy_fraction > 0.0 && uniform(rng, 0.0, 1.0) < sm.shared_policy_fraction) {
    draws.policies = {draw_policy(sm.traffic_policies, rng)};
  }
  return build_scenario(c.scene.kind, L, d, gap, fm_gap, c.scene.stream_extent_m, draws, rng);
}

Limits sample_ego_limits(const config::Config& c, Rng& rng) {
  Limits lim = c.scene.limits;
  const auto& sm = c.sampling;
  if (!(sm.ego_a_min_mps2 == Range{})) lim.a_min_mps2 = draw(sm.ego_a_min_mps2, rng);
  if (!(sm.ego_a_max_mps2 == Range{})) lim.a_max_mps2 = draw(sm.ego_a_max_mps2, rng);
  return lim;
}

namespace {

Scenario test_scenario(const config::Config& c, const GridCell& cell, VehicleDraws draws) {
  const auto& t = c.test;
  draws.speed_mps = {cell.speed_mps, cell.speed_mps};
  draws.traffic_length_m = {t.length_m, t.length_m};
  draws.merge_length_m = t.length_m;
  draws.tiv_threshold_s = {t.tiv_threshold_s, t.tiv_threshold_s};
  Rng unused(0);  // every draw is degenerate
  return build_scenario(c.scene.kind, cell.ramp_length_m, cell.differential_m, cell.gap_m,
                        cell.gap_m, c.scene.stream_extent_m, draws, unused);
}

}  // namespace

Scenario test_scenario(const config::Config& c, const GridCell& cell, TrafficPolicy policy) {
  VehicleDraws draws;
  draws.policies = {policy};
  return test_scenario(c, cell, draws);
}

Scenario test_scenario(const config::Config& c, const GridCell& cell,
                       const config::TrafficMix& mix) {
  VehicleDraws draws;
  draws.mix = mix;
  return test_scenario(c, cell, draws);
}

TrafficSpan traffic_span_needed(const config::Config& c) {
  TrafficSpan span{std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()};
  const auto widen = [&span](const Scenario& s, const char* from) {
    for (const VehicleSpec& v : s.vehicles) {
      if (v.role != Role::kTraffic) continue;
      if (v.x_m < span.lo_m) span = {v.x_m, span.hi_m, from, span.hi_from};
      if (v.x_m > span.hi_m) span = {span.lo_m, v.x_m, span.lo_from, from};
    }
  };
  // training: the ranges' ends with the longest vehicles (spacing grows with length and gap)
  const auto& sm = c.sampling;
  VehicleDraws longest;
  longest.traffic_length_m = {sm.traffic_length_m.hi, sm.traffic_length_m.hi};
  longest.merge_length_m = sm.merge_length_m;
  Rng unused(0);  // every draw is degenerate
  for (double L : {sm.ramp_length_m.lo, sm.ramp_length_m.hi}) {
    for (double d : {sm.differential_m.lo, sm.differential_m.hi}) {
      for (double g : {sm.gap_m.lo, sm.gap_m.hi}) {
        widen(build_scenario(c.scene.kind, L, d, g, sm.front_merge_gap_m.lo,
                             c.scene.stream_extent_m, longest, unused),
              "sampling");
      }
    }
  }
  for (const GridCell& cell : test_grid(c.test)) {
    widen(test_scenario(c, cell, TrafficPolicy::kConstant), "test");
  }
  return span;
}

std::vector<GridCell> test_grid(const config::TestConfig& t) {
  std::vector<GridCell> cells;
  for (double v : t.speeds_mps) {
    for (double g : t.gaps_m) {
      for (double L : t.ramp_lengths_m) {
        for (double d : t.differentials_m) cells.push_back({g, L, d, v});
      }
    }
  }
  return cells;
}

VehicleSpec stream_vehicle(const StreamSpec& stream, double x_m, double speed_mps, Rng& rng) {
  VehicleSpec v;
  v.role = Role::kTraffic;
  v.lane = LaneGroup::kTraffic;
  v.x_m = x_m;
  v.speed_mps = speed_mps;
  v.length_m = draw(stream.length_m, rng);
  v.policy = draw_policy(stream.policies, rng);
  v.tiv_threshold_s = draw(stream.tiv_threshold_s, rng);
  return v;
}

std::optional<VehicleSpec> next_stream_vehicle(const StreamSpec& stream,
                                               const TrafficSnapshot& snap, Rng& rng) {
  const VehicleState* rear = nullptr;
  for (const VehicleState& v : snap.vehicles) {
    if (v.role == Role::kTraffic && (rear == nullptr || v.x_m < rear->x_m)) rear = &v;
  }
  if (rear == nullptr) return std::nullopt;
  const double x = rear->x_m - rear->length_m - stream.gap_m;
  if (x < stream.insert_x_m) return std::nullopt;
  return stream_vehicle(stream, x, rear->speed_mps, rng);
}

}  // namespace rampmerge::scenario
