#include "ideal/oracle.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <sstream>

#include "core/assert.hpp"
#include "core/format.hpp"
#include "core/kinematics.hpp"
#include "core/rng.hpp"

namespace rampmerge::ideal {

using scenario::LaneGroup;
using scenario::Role;

std::string_view to_string(Table t) {
  return t == Table::kCooperative ? "cooperative" : "ego_vs_constant";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The ego's smallest clearance in the step from `before` to `after` (the ego is slot 0, first):
// at the merge instant against every traffic-lane body (as detect_events places them), and at the
// step's end against every vehicle in its lane. Only for choosing among plans: the collision
// rule itself is reward::detect_events.
double ego_clearance(const TrafficSnapshot& before, const TrafficSnapshot& after, double dt_s) {
  const VehicleState& e0 = before.vehicles.front();
  const VehicleState& e1 = after.vehicles.front();
  double m = kInf;
  if (e0.lane == LaneGroup::kRamp && e1.lane == LaneGroup::kTraffic) {
    const auto crossing = crossing_time(e0.x_m, e0.speed_mps, e1.x_m, e1.speed_mps, 0.0, dt_s);
    const double t = crossing.value_or(e0.x_m >= 0.0 ? 0.0 : dt_s);
    for (size_t i = 1; i < after.vehicles.size(); ++i) {
      const VehicleState& o1 = after.vehicles[i];
      const VehicleState* o0 = before.find(o1.slot);
      if (o0 == nullptr || o0->lane != LaneGroup::kTraffic) continue;
      const double xo = position_within_step(o0->x_m, o0->speed_mps, o1.speed_mps, t, dt_s);
      m = std::min(m, -reward::body_overlap(0.0, e1.length_m, xo, o1.length_m));
    }
  }
  for (size_t i = 1; i < after.vehicles.size(); ++i) {
    const VehicleState& o1 = after.vehicles[i];
    if (o1.lane != e1.lane) continue;
    m = std::min(m, -reward::body_overlap(e1.x_m, e1.length_m, o1.x_m, o1.length_m));
  }
  return m;
}

}  // namespace

// Everything but the ego, simulated lazily as far as some ego plan needs it.
struct Oracle::Background {
  Rollout rollout;
  std::vector<TrafficSnapshot> snaps;  // snaps[n]: after n steps
  int end_step = INT_MAX;              // the step whose events end the episode without the ego

  Background(const config::Config& c, const scenario::Scenario& sc, const Drivers& d)
      : rollout(c, sc, d, false) {
    snaps.push_back(rollout.snapshot());
  }

  // Simulates up to step n or the background's own end; returns min(n, end_step).
  int extend(int n) {
    while (int(snaps.size()) <= n && !rollout.done()) {
      rollout.step();
      snaps.push_back(rollout.snapshot());
      if (rollout.done()) end_step = rollout.steps();
    }
    return std::min(n, end_step);
  }
};

Oracle::Oracle(const config::Config& config, SearchOptions options)
    : config_(config), options_(std::move(options)) {
  ego_limits_ = config_.scene.limits;
  if (config_.test.ego_limited()) {
    ego_limits_.a_min_mps2 = config_.test.ego_limits_mps2.lo;
    ego_limits_.a_max_mps2 = config_.test.ego_limits_mps2.hi;
  }
  ego_plans_ = merge_strategies(ego_limits_, config_.scene.max_steps, options_.ego);
  // farther than this from the ego's front at a step's end, no body can touch the ego within the
  // step: two of the longest bodies, two steps at v_max, and room to spare
  const double longest = std::max({config_.test.length_m, config_.sampling.traffic_length_m.hi,
                                   config_.sampling.merge_length_m});
  local_window_m_ =
      2.0 * longest + 2.0 * config_.scene.limits.v_max_mps * config_.scene.limits.dt_s + 10.0;
  front_plans_ =
      merge_strategies(config_.scene.limits, config_.scene.max_steps, options_.front_merge);
}

Oracle::Track Oracle::make_track(const Plan& plan, const scenario::VehicleSpec& v,
                                 const Limits& lim) const {
  Track t;
  t.plan = plan;
  VehicleState e{0, Role::kEgo, LaneGroup::kRamp, v.x_m, v.speed_mps, v.length_m};
  t.states.push_back({e.x_m, e.speed_mps});
  for (int n = 0; n < config_.scene.max_steps; ++n) {
    // the step rule for the ego alone, as Rollout::step applies it to every vehicle
    const reward::Command c = reward::command_for(e, plan.accel(n), lim);
    e = reward::advance(e, c, lim.dt_s);
    t.states.push_back({e.x_m, e.speed_mps});
    if (c.merges) {
      t.cross_step = n + 1;
      break;
    }
  }
  return t;
}

const std::vector<Oracle::Track>& Oracle::tracks_for(double ramp_length_m,
                                                     const scenario::VehicleSpec& ego) {
  const std::pair<double, double> key{ramp_length_m, ego.speed_mps};
  auto it = tracks_.find(key);
  if (it != tracks_.end()) return it->second;
  std::vector<Track> tracks;
  std::map<double, Track> constant;  // the constant plans' tracks, by a
  for (const Plan& p : ego_plans_) {
    if (p.is_constant()) {
      tracks.push_back(make_track(p, ego, ego_limits_));
      constant.emplace(p.a1_mps2, tracks.back());
      continue;
    }
    // a switch after the constant a1 plan has crossed changes nothing
    const auto base = constant.find(p.a1_mps2);
    RM_ASSERT(base != constant.end(), "bang-bang plan without its constant plan");
    const Track& b = base->second;
    if (b.cross_step > 0 && p.switch_step >= b.cross_step) continue;
    // braking to a stop and then holding speed 0 is the constant a_min plan
    if (p.a2_mps2 == 0.0 && p.a1_mps2 < 0.0 && size_t(p.switch_step) < b.states.size() &&
        b.states[size_t(p.switch_step)].v_mps == 0.0) {
      continue;
    }
    tracks.push_back(make_track(p, ego, ego_limits_));
  }
  return tracks_.emplace(key, std::move(tracks)).first->second;
}

Oracle::Judgement Oracle::judge(Background& bg, const Track& track,
                                const scenario::VehicleSpec& ego) {
  const double dt = config_.scene.limits.dt_s;
  const double tol = config_.scene.collision_tolerance_m;
  const int max_steps = config_.scene.max_steps;

  // the step that ends the episode: the ego's merge, the background's own end, the step limit,
  // or (full scene) the ego running into the front merge vehicle on the ramp
  const int limit = track.cross_step > 0 ? track.cross_step : max_steps;
  int n_end = bg.extend(limit);
  auto ego_at = [&](int n) {
    const Motion& m = track.states[size_t(n)];
    const bool merged = track.cross_step > 0 && n >= track.cross_step;
    return VehicleState{0,     Role::kEgo, merged ? LaneGroup::kTraffic : LaneGroup::kRamp,
                        m.x_m, m.v_mps,    ego.length_m};
  };
  double margin = kInf;
  for (int n = 1; n < n_end; ++n) {
    // before the end step the ego's only possible event is an in-lane overlap on the ramp, and
    // the only other ramp vehicle is the front merge vehicle (full scene)
    const auto& vs = bg.snaps[size_t(n)].vehicles;
    if (vs.empty() || vs.front().lane != LaneGroup::kRamp) break;  // none on the ramp from here on
    const VehicleState& f = vs.front();
    const Motion& e = track.states[size_t(n)];
    const double ov = reward::body_overlap(e.x_m, ego.length_m, f.x_m, f.length_m);
    margin = std::min(margin, -ov);
    if (ov > tol) {
      n_end = n;
      break;
    }
  }

  // judge the end step with the project's own event and outcome code. In a long stream,
  // vehicles far from the ego are left out: every rule is local (merge-point overlap at the
  // crossing, in-lane overlap of neighbours), and the vehicles of an x interval give a subset of
  // the full snapshot's neighbour pairs that holds every pair with the ego. The background's own
  // collisions in this step, if any, are known from the background
  const TrafficSnapshot& b0 = bg.snaps[size_t(n_end - 1)];
  const TrafficSnapshot& b1 = bg.snaps[size_t(n_end)];
  const VehicleState e0 = ego_at(n_end - 1);
  const VehicleState e1 = ego_at(n_end);
  const bool local = options_.local_judge && b1.vehicles.size() > 8;
  before_.step = n_end - 1;
  after_.step = n_end;
  before_.vehicles.assign(1, e0);
  after_.vehicles.assign(1, e1);
  for (size_t i = 0, k = 0; i < b1.vehicles.size(); ++i) {
    const VehicleState& o1 = b1.vehicles[i];
    if (local && std::abs(o1.x_m - e1.x_m) > local_window_m_) continue;
    after_.vehicles.push_back(o1);
    // the same vehicle before the step (slots are sorted; new stream vehicles are not there yet)
    while (k < b0.vehicles.size() && b0.vehicles[k].slot < o1.slot) ++k;
    if (k < b0.vehicles.size() && b0.vehicles[k].slot == o1.slot)
      before_.vehicles.push_back(b0.vehicles[k]);
  }
  Judgement j;
  j.outcome = reward::judge_step(before_, after_, {dt, tol, max_steps}, events_);
  if (local && n_end == bg.end_step && !events_.collided(0)) {
    // the background's own collision (traffic, or the front merge vehicle's) may lie outside the
    // window; without the ego in it, the episode ends as the background does
    j.outcome = bg.rollout.outcome();
  }
  RM_ASSERT(j.outcome != Outcome::kRunning, "the oracle's end step did not end the episode");
  j.steps = n_end;
  j.margin_m = std::min(margin, ego_clearance(before_, after_, dt));
  for (const auto& c : events_.collisions) {
    if (c.involves(0)) {
      j.hit_slot = c.first_slot == 0 ? c.second_slot : c.first_slot;
      break;
    }
  }
  return j;
}

std::vector<TrafficStrategy> Oracle::traffic_strategies(const scenario::Scenario& sc) const {
  const Limits& lim = config_.scene.limits;
  const size_t n = sc.vehicles.size();
  std::vector<int> traffic;  // slots of the traffic vehicles, upstream first
  for (size_t s = 0; s < n; ++s) {
    if (sc.vehicles[s].role == Role::kTraffic) traffic.push_back(int(s));
  }
  std::vector<TrafficStrategy> out;
  auto base = [&] {
    Drivers d;
    d.by_slot.assign(n, Driver::constant_rule());
    d.stream = Driver::constant_rule();
    return d;
  };
  out.push_back({"constant rule", base()});

  const double lo = lim.a_min_mps2, hi = lim.a_max_mps2;
  if (sc.kind != config::SceneKind::kFullScene) {
    // every vehicle at a_min, a_max or 0, each on its own: 3^n combinations
    const double values[3] = {lo, hi, 0.0};
    size_t combos = 1;
    for (size_t i = 0; i < traffic.size(); ++i) combos *= 3;
    for (size_t c = 0; c < combos; ++c) {
      Drivers d = base();
      std::string name;
      size_t code = c;
      for (size_t i = 0; i < traffic.size(); ++i, code /= 3) {
        const double a = values[code % 3];
        d.by_slot[size_t(traffic[i])] = Driver::fixed(a);
        const char* who = traffic.size() == 1 ? "T" : (i == 0 ? "R" : (i == 1 ? "F" : "V"));
        name += (name.empty() ? "" : " ") + std::string(who) + "=" + format::brief(a);
      }
      out.push_back({name, d});
    }
    return out;
  }

  // full scene: the whole stream (new vehicles too) at one extreme or 0
  for (double a : {hi, lo, 0.0}) {
    Drivers d = base();
    for (int s : traffic) d.by_slot[size_t(s)] = Driver::fixed(a);
    d.stream = Driver::fixed(a);
    out.push_back({"stream " + format::brief(a), d});
  }
  // the split family: traffic ahead of split j accelerates, the rest (and new vehicles) brakes,
  // which opens the widest gap at j; splits nearest the ego first
  const double x_ego = sc.vehicles.front().x_m;
  std::vector<size_t> splits(traffic.size() + 1);
  for (size_t j = 0; j < splits.size(); ++j) splits[j] = j;
  auto split_x = [&](size_t j) {
    if (j == 0) return sc.vehicles[size_t(traffic.front())].x_m - 1e9;
    return sc.vehicles[size_t(traffic[j - 1])].x_m;
  };
  std::stable_sort(splits.begin(), splits.end(), [&](size_t a, size_t b) {
    return std::abs(split_x(a) - x_ego) < std::abs(split_x(b) - x_ego);
  });
  for (size_t j : splits) {
    Drivers d = base();
    for (size_t i = 0; i < traffic.size(); ++i)
      d.by_slot[size_t(traffic[i])] = Driver::fixed(i >= j ? hi : lo);
    d.stream = Driver::fixed(lo);
    out.push_back({"split " + std::to_string(j) + " (ahead " + format::brief(hi) + ", behind " +
                       format::brief(lo) + ")",
                   d});
  }
  return out;
}

Verdict Oracle::refine(const scenario::Scenario& sc, Background& bg,
                       const std::vector<Track>& tracks, const std::optional<Plan>& front,
                       const std::string& traffic) {
  const scenario::VehicleSpec& ego = sc.vehicles.front();
  // the constant plans by a, with what they hit
  std::vector<std::pair<double, Judgement>> grid;
  for (const Track& t : tracks) {
    if (t.plan.is_constant()) grid.emplace_back(t.plan.a1_mps2, judge(bg, t, ego));
  }
  std::sort(grid.begin(), grid.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  Verdict best;
  auto consider = [&](double a, const Judgement& j) {
    if (!avoids(j.outcome)) return;
    const bool better = best.unavoidable ||
                        (j.outcome == Outcome::kSuccess && best.outcome != Outcome::kSuccess) ||
                        (j.outcome == best.outcome && j.margin_m > best.margin_m);
    if (!better) return;
    best.unavoidable = false;
    best.outcome = j.outcome;
    best.steps = j.steps;
    best.margin_m = j.margin_m;
    best.ego = Plan::constant(a);
    best.front_merge = front;
    best.traffic = traffic;
  };
  for (size_t i = 0; i + 1 < grid.size(); ++i) {
    const auto& [a_lo, j_lo] = grid[i];
    const auto& [a_hi, j_hi] = grid[i + 1];
    if (avoids(j_lo.outcome) || avoids(j_hi.outcome) || j_lo.hit_slot == j_hi.hit_slot) continue;
    // crossing time moves continuously with a: a free window between two hit vehicles lies
    // between the two plans, so bisect on a
    double lo = a_lo, hi = a_hi;
    for (int it = 0; it < options_.refine_iterations && best.unavoidable; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      const Judgement j = judge(bg, make_track(Plan::constant(mid), ego, ego_limits_), ego);
      if (avoids(j.outcome)) {
        consider(mid, j);
        // widen to the window's middle: bisect both of its edges, then try the centre
        double l_hit = lo, l_free = mid, r_free = mid, r_hit = hi;
        for (int k = 0; k < options_.refine_iterations; ++k) {
          const double m1 = 0.5 * (l_hit + l_free);
          if (avoids(judge(bg, make_track(Plan::constant(m1), ego, ego_limits_), ego).outcome))
            l_free = m1;
          else
            l_hit = m1;
          const double m2 = 0.5 * (r_free + r_hit);
          if (avoids(judge(bg, make_track(Plan::constant(m2), ego, ego_limits_), ego).outcome))
            r_free = m2;
          else
            r_hit = m2;
        }
        const double centre = 0.5 * (l_free + r_free);
        consider(centre, judge(bg, make_track(Plan::constant(centre), ego, ego_limits_), ego));
        break;
      }
      (j.hit_slot == j_lo.hit_slot ? lo : hi) = mid;
    }
  }
  return best;
}

Verdict Oracle::search(const scenario::Scenario& sc, const std::vector<TrafficStrategy>& strategies,
                       bool first_good, const Drivers& fallback) {
  const scenario::VehicleSpec& ego = sc.vehicles.front();
  const std::vector<Track>& tracks = tracks_for(sc.ramp_length_m, ego);

  // the front merge vehicle's plans (full scene, when it starts on the ramp)
  std::vector<std::optional<Plan>> fronts;
  if (sc.vehicles.size() > 1 && sc.vehicles[1].role == Role::kFrontMerge) {
    std::map<double, int> crosses;
    for (const Plan& p : front_plans_) {
      if (p.is_constant()) {
        crosses[p.a1_mps2] = make_track(p, sc.vehicles[1], config_.scene.limits).cross_step;
      } else {
        const int c = crosses.at(p.a1_mps2);
        if (c > 0 && p.switch_step >= c) continue;
      }
      fronts.emplace_back(p);
    }
  } else {
    fronts.emplace_back(std::nullopt);
  }

  Verdict best;
  Drivers best_drivers;
  auto better = [&](const Judgement& j) {
    if (best.unavoidable) return true;
    if ((j.outcome == Outcome::kSuccess) != (best.outcome == Outcome::kSuccess)) {
      return j.outcome == Outcome::kSuccess;
    }
    const double g = options_.good_margin_m;
    return std::min(j.margin_m, g) > std::min(best.margin_m, g);
  };
  auto done = [&] {
    if (best.unavoidable) return false;
    return !first_good ||
           (best.outcome == Outcome::kSuccess && best.margin_m >= options_.good_margin_m);
  };

  for (const TrafficStrategy& ts : strategies) {
    for (const auto& front : fronts) {
      Drivers drivers = ts.drivers;
      if (front) drivers.by_slot[1] = Driver::follow(*front);
      Background bg(config_, sc, drivers);
      for (const Track& t : tracks) {
        const Judgement j = judge(bg, t, ego);
        if (!avoids(j.outcome) || !better(j)) continue;
        best.unavoidable = false;
        best.outcome = j.outcome;
        best.steps = j.steps;
        best.margin_m = j.margin_m;
        best.ego = t.plan;
        best.front_merge = front;
        best.traffic = ts.name;
        best_drivers = drivers;
        if (done()) break;
      }
      if (done()) break;
    }
    if (done()) break;
  }

  // windows narrower than the constant grid, only where the grid found none
  if (best.unavoidable && options_.refine_iterations > 0) {
    for (const TrafficStrategy& ts : strategies) {
      for (const auto& front : fronts) {
        Drivers drivers = ts.drivers;
        if (front) drivers.by_slot[1] = Driver::follow(*front);
        Background bg(config_, sc, drivers);
        const Verdict v = refine(sc, bg, tracks, front, ts.name);
        if (!v.unavoidable) {
          best = v;
          best_drivers = drivers;
          break;
        }
      }
      if (!best.unavoidable) break;
    }
  }

  if (best.unavoidable) {
    // report what the gentlest plan comes to against the fallback traffic
    Drivers drivers = fallback;
    if (fronts.front()) drivers.by_slot[1] = Driver::follow(*fronts.front());
    Background bg(config_, sc, drivers);
    const Judgement j = judge(bg, tracks.front(), ego);
    best.outcome = j.outcome;
    best.steps = j.steps;
    best.margin_m = j.margin_m;
    best.ego = tracks.front().plan;
    best.front_merge = fronts.front();
    best.traffic = strategies.empty() ? "" : strategies.front().name;
    best_drivers = drivers;
  }
  verify(sc, best, best_drivers);
  return best;
}

void Oracle::verify(const scenario::Scenario& sc, const Verdict& v, const Drivers& drivers) const {
  // the chosen strategy, re-run as one whole episode with the ego in the scene all along
  Drivers d = drivers;
  d.by_slot[0] = Driver::follow(v.ego);
  if (v.front_merge) d.by_slot[1] = Driver::follow(*v.front_merge);
  const RolloutResult r = run_episode(config_, sc, d);
  if (r.outcome != v.outcome || r.steps != v.steps) {
    std::fprintf(
        stderr,
        "ideal oracle: cell gap %g L %g d %g, plan %s: the search judged %s after %d steps, "
        "the whole episode ends %s after %d\n",
        sc.gap_m, sc.ramp_length_m, sc.differential_m, v.ego.describe().c_str(),
        std::string(reward::to_string(v.outcome)).c_str(), v.steps,
        std::string(reward::to_string(r.outcome)).c_str(), r.steps);
  }
  RM_ASSERT(r.outcome == v.outcome && r.steps == v.steps,
            "oracle shortcut disagrees with a whole episode");
}

CellSolution Oracle::solve(const scenario::GridCell& cell) {
  const scenario::Scenario sc =
      scenario::test_scenario(config_, cell, config::TrafficPolicy::kConstant);
  CellSolution s;
  s.cell = cell;
  std::vector<TrafficStrategy> strategies = traffic_strategies(sc);
  const Drivers constant_rule = strategies.front().drivers;
  s.ego_vs_constant = search(sc, {strategies.front()}, true, constant_rule);
  // constant-rule traffic is one of the cooperative strategies, so what the ego avoids against
  // it is avoidable cooperatively too (and the constant rule need not be searched again)
  if (!s.ego_vs_constant.unavoidable) {
    s.cooperative = s.ego_vs_constant;
  } else {
    strategies.erase(strategies.begin());
    s.cooperative = search(sc, strategies, false, constant_rule);
  }
  return s;
}

Drivers Oracle::random_drivers(const scenario::Scenario& sc, uint64_t seed) {
  Drivers d;
  d.by_slot.assign(sc.vehicles.size(), Driver::constant_rule());
  for (size_t s = 0; s < sc.vehicles.size(); ++s) {
    if (sc.vehicles[s].role != Role::kTraffic) continue;
    RM_ASSERT(sc.vehicles[s].policy != config::TrafficPolicy::kReactive,
              "reactive traffic is not in the oracle's world");
    d.by_slot[s] = Driver::spec_policy();
  }
  d.stream = Driver::spec_policy();
  d.seed = seed;
  return d;
}

Verdict Oracle::solve_random_episode(const scenario::Scenario& sc, uint64_t seed) {
  const Drivers d = random_drivers(sc, seed);
  return search(sc, {{"random seed " + std::to_string(seed), d}}, true, d);
}

SharedPlan Oracle::best_shared_plan(const scenario::Scenario& sc,
                                    const std::vector<uint64_t>& seeds) {
  RM_ASSERT(!seeds.empty(), "a shared plan needs at least one episode");
  const scenario::VehicleSpec& ego = sc.vehicles.front();
  const bool front_on_ramp = sc.vehicles.size() > 1 && sc.vehicles[1].role == Role::kFrontMerge;

  // each episode's clairvoyant verdict: the count no pair can beat, and the candidates
  SharedPlan best;
  std::vector<Plan> ego_first;
  std::vector<std::optional<Plan>> fronts;
  for (uint64_t seed : seeds) {
    const Verdict v = solve_random_episode(sc, seed);
    best.unavoidable += v.unavoidable;
    if (std::find(ego_first.begin(), ego_first.end(), v.ego) == ego_first.end())
      ego_first.push_back(v.ego);
    const std::optional<Plan> f = front_on_ramp ? v.front_merge : std::nullopt;
    if (std::find(fronts.begin(), fronts.end(), f) == fronts.end()) fronts.push_back(f);
  }
  // the episodes' own plans first (a good count early prunes the rest), then the strategy set
  std::vector<Track> tracks;
  for (const Plan& p : ego_first) tracks.push_back(make_track(p, ego, ego_limits_));
  for (const Track& t : tracks_for(sc.ramp_length_m, ego)) {
    if (std::find(ego_first.begin(), ego_first.end(), t.plan) == ego_first.end())
      tracks.push_back(t);
  }

  best.collisions = INT_MAX;
  for (const std::optional<Plan>& front : fronts) {
    std::deque<Background> bgs;
    for (uint64_t seed : seeds) {
      Drivers d = random_drivers(sc, seed);
      if (front) d.by_slot[1] = Driver::follow(*front);
      bgs.emplace_back(config_, sc, d);
    }
    for (const Track& t : tracks) {
      int k = 0;
      for (Background& bg : bgs) {
        if (!avoids(judge(bg, t, ego).outcome) && ++k >= best.collisions) break;
      }
      if (k < best.collisions) {
        best.collisions = k;
        best.ego = t.plan;
        best.front_merge = front;
        if (k == best.unavoidable) break;
      }
    }
    if (best.collisions == best.unavoidable) break;
  }

  // the chosen pair, re-run as whole episodes with the ego in the scene all along
  int whole = 0;
  for (uint64_t seed : seeds) {
    Drivers d = random_drivers(sc, seed);
    d.by_slot[0] = Driver::follow(best.ego);
    if (best.front_merge) d.by_slot[1] = Driver::follow(*best.front_merge);
    whole += run_episode(config_, sc, d).outcome == Outcome::kCollision;
  }
  RM_ASSERT(whole == best.collisions, "shared-plan search disagrees with whole episodes");
  return best;
}

Verdict Oracle::replan_episode(const scenario::Scenario& sc, uint64_t seed) {
  return replan_episode(sc, random_drivers(sc, seed), config_.test.replan_every_steps,
                        config_.test.replan_futures);
}

Verdict Oracle::replan_episode(const scenario::Scenario& sc, const Drivers& traffic,
                               int every_steps, int futures) {
  RM_ASSERT(every_steps >= 1 && futures >= 1, "replanning needs a period and a future");
  const uint64_t seed = traffic.seed;
  const scenario::VehicleSpec& ego = sc.vehicles.front();
  const double g = options_.good_margin_m;
  auto future_seed = [&](int step, int k) {
    return derive_seed(seed, "replan", uint64_t(step) * uint64_t(futures) + uint64_t(k));
  };

  // the futures of a decision at step t: the traffic's own past up to t, then fresh draws
  auto future = [&](const Drivers& base, int t, int k) {
    Drivers d = base;
    while (!d.reseeds.empty() && d.reseeds.back().step >= t) d.reseeds.pop_back();
    d.reseeds.push_back({t, future_seed(t, k)});
    return d;
  };

  // the full scene's front merge vehicle decides first, each time, from its constant plans: the
  // one with the fewest of its own merge collisions over the futures, counted until kFrontWatch
  // steps after its crossing (its later driving ends few episodes); it stops deciding after that
  const bool has_front = sc.vehicles.size() > 1 && sc.vehicles[1].role == Role::kFrontMerge;
  constexpr int kFrontWatch = 20;
  std::vector<Plan> front_bases;
  for (const Plan& p : front_plans_) {
    if (p.is_constant()) front_bases.push_back(p);
  }
  std::optional<Plan> front;
  std::vector<double> front_committed;
  int front_watch_end = INT_MAX;  // the step after which the front merge vehicle stops deciding

  Drivers truth = traffic;
  std::vector<double> committed;  // the ego's accelerations of the steps decided so far
  for (int t = 0;; t += every_steps) {
    if (has_front && t <= front_watch_end) {
      int best_n = INT_MAX;
      for (const Plan& base : front_bases) {
        Plan p = base;
        p.prefix = front_committed;
        const int cross = make_track(p, sc.vehicles[1], config_.scene.limits).cross_step;
        const int until = std::min(config_.scene.max_steps,
                                   (cross > 0 ? cross : config_.scene.max_steps) + kFrontWatch);
        int n = 0;
        for (int k = 0; k < futures && n <= best_n; ++k) {
          Drivers d = future(truth, t, k);
          d.by_slot[1] = Driver::follow(p);
          Background bg(config_, sc, d);
          n += bg.extend(until) == bg.end_step && bg.rollout.outcome() == Outcome::kCollision;
        }
        if (n < best_n) {
          best_n = n;
          front = std::move(p);
          front_watch_end = until;
          if (best_n == 0) break;
        }
      }
      truth.by_slot[1] = Driver::follow(*front);
    }

    std::deque<Background> bgs;
    for (int k = 0; k < futures; ++k) bgs.emplace_back(config_, sc, future(truth, t, k));
    int best_n = INT_MAX;
    double best_margin = -kInf;
    Plan best;
    for (const Plan& base : ego_plans_) {
      Plan p = base;
      p.prefix = committed;
      const Track track = make_track(p, ego, ego_limits_);
      int n = 0;
      double margin = kInf;
      for (Background& bg : bgs) {
        const Judgement j = judge(bg, track, ego);
        n += !avoids(j.outcome);
        margin = std::min(margin, std::min(j.margin_m, g));
        if (n > best_n) break;
      }
      if (n < best_n || (n == best_n && margin > best_margin)) {
        best_n = n;
        best_margin = margin;
        best = std::move(p);
        if (best_n == 0 && best_margin >= g) break;
      }
    }
    // commit the decision's steps; the episode's own draws say whether it ends before the next
    Drivers d = truth;
    d.by_slot[0] = Driver::follow(best);
    const RolloutResult r = run_episode(config_, sc, d);
    if (r.steps <= t + every_steps) {
      Verdict v;
      v.unavoidable = r.outcome == Outcome::kCollision;
      v.outcome = r.outcome;
      v.steps = r.steps;
      v.ego = best;
      v.front_merge = front;
      v.traffic = "random seed " + std::to_string(seed) + ", replanned";
      return v;
    }
    for (int n = t; n < t + every_steps; ++n) {
      committed.push_back(best.accel(n));
      if (front) front_committed.push_back(front->accel(n));
    }
  }
}

std::vector<CellSolution> solve_grid(const config::Config& config, const SearchOptions& options) {
  Oracle oracle(config, options);
  std::vector<CellSolution> out;
  for (const auto& cell : scenario::test_grid(config.test)) out.push_back(oracle.solve(cell));
  return out;
}

}  // namespace rampmerge::ideal
