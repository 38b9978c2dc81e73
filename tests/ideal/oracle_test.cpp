// The ideal-table oracle on cells checked by hand, its tables' relations, and its shortcuts
// against the plain whole-episode simulation.
//
// Common to the hand cases: test speed 25 m/s, length 5 m, dt 0.1 s, a in [-5, 4]. The ego's
// front starts L before the goal; x_ref = -L - d. Under a constant acceleration a the ballistic
// update is exact constant-acceleration motion at the step points, and crossing_time solves the
// same parabola inside the step, so the ego reaches the goal at T with L = 25 T + a T^2 / 2:
//   L = 10: T(a_max) = 0.3881 s, T(0) = 0.4 s, T(a_min) = 0.4175 s
//   L = 30: T(a_max) = 1.1026 s, T(0) = 1.2 s, T(a_min) = 1.3944 s
// Braking from 25 m/s stops after 62.5 m, so for L < 62.5 m every plan crosses, between T(a_max)
// and T(a_min) (position is monotone in a, so no bang-bang plan crosses earlier or later).
// The ego's body at the crossing is [-5, 0]; a traffic body [x - 5, x] overlaps it unless
// x <= -5 or x - 5 >= 0 (touching, overlap 0, is not a collision).
#include <gtest/gtest.h>

#include <set>
#include <tuple>

#include "ideal/oracle.hpp"
#include "ideal/rollout.hpp"
#include "policy/policy.hpp"

namespace rampmerge::ideal {
namespace {

using config::SceneKind;
using reward::Outcome;
using scenario::GridCell;
using Cell = std::tuple<double, double, double>;  // gap, L, d

// A shipped config ("three_vehicle", ...).
config::Config scene(const std::string& name) {
  return config::load_config(std::string(RAMPMERGE_SOURCE_DIR) + "/configs/" + name + ".toml");
}

CellSolution solve(const config::Config& c, double gap, double L, double d) {
  Oracle o(c);
  return o.solve(GridCell{gap, L, d});
}

std::set<Cell> unavoidable(const std::vector<CellSolution>& cells, Table t) {
  std::set<Cell> s;
  for (const auto& c : cells) {
    if (c.table(t).unavoidable)
      s.insert({c.cell.gap_m, c.cell.ramp_length_m, c.cell.differential_m});
  }
  return s;
}

// two_vehicle: the one traffic vehicle T has no leader (TIV = 100 m / 25 m/s = 4 s > 0.8 s), so
// under the constant rule it keeps 25 m/s. The ego's offset to T at its crossing is
// rel = x_ego - x_T = d + L - 25 T; it avoids T iff rel >= 5 (ahead) or rel <= -5 (behind).
TEST(OracleTwoVehicle, ShortRampsByHand) {
  const auto c = scene("two_vehicle");
  // L = 10, d = 0: rel ranges over [10 - 25 * 0.4175, 10 - 25 * 0.3881] = [-0.44, 0.30], and even
  // with T braking (or accelerating) as well it moves by at most 2.5 T^2 = 0.44 m more: unavoidable
  const auto a = solve(c, 25, 10, 0);
  EXPECT_TRUE(a.ego_vs_constant.unavoidable);
  EXPECT_TRUE(a.cooperative.unavoidable);
  EXPECT_EQ(a.ego_vs_constant.outcome, Outcome::kCollision);
  // L = 10, d = 5: at a = 0, rel = 5: the ego crosses at 0.4 s with T's front exactly at its rear
  // (touching); a_max gives rel = 5.30 m
  const auto b = solve(c, 25, 10, 5);
  EXPECT_FALSE(b.ego_vs_constant.unavoidable);
  EXPECT_EQ(b.ego_vs_constant.outcome, Outcome::kSuccess);
  // L = 10, d = -5: rel = -5 at a = 0 (touching behind T), -5.44 at a_min
  EXPECT_FALSE(solve(c, 25, 10, -5).ego_vs_constant.unavoidable);
  // L = 30, d = 0: rel in [30 - 25 * 1.3944, 30 - 25 * 1.1026] = [-4.86, 2.43]: unavoidable against
  // constant traffic; cooperatively T accelerates (+2 T^2 = 3.89 m at 1.3944 s) while the ego
  // brakes: rel = -8.75 <= -5
  const auto e = solve(c, 25, 30, 0);
  EXPECT_TRUE(e.ego_vs_constant.unavoidable);
  EXPECT_FALSE(e.cooperative.unavoidable);
  EXPECT_EQ(e.cooperative.outcome, Outcome::kSuccess);
  // L = 40, d = 0: braking crosses at T = 2 s (-2.5 T^2 + 25 T = 40): rel = 40 - 50 = -10
  const auto f = solve(c, 25, 40, 0);
  EXPECT_FALSE(f.ego_vs_constant.unavoidable);
  // L = 100 > 62.5: the ego can also brake to a stop; any plan that avoids is fine, success first
  const auto g = solve(c, 25, 100, 0);
  EXPECT_FALSE(g.ego_vs_constant.unavoidable);
  EXPECT_EQ(g.ego_vs_constant.outcome, Outcome::kSuccess);
}

// The whole two_vehicle grid follows from the same formulas: |d| >= 10 is clear at a = 0,
// |d| = 5 touches at a = 0; d = 0 needs a 5 m shift, which braking reaches from L = 40 on
// (rel(30) = -4.86, rel(40) = -10), and cooperatively from L = 30 on (L = 20: ego braking and T
// accelerating give 20 - 25 * 0.8769 - 2 * 0.8769^2 = -3.46; ego accelerating and T braking
// give 20 - 25 * 0.7545 + 2.5 * 0.7545^2 = 2.56). The gap does not exist in this scene.
TEST(OracleTwoVehicle, WholeGridMatchesTheHandFormula) {
  const auto c = scene("two_vehicle");
  const auto cells = solve_grid(c);
  std::set<Cell> evc, coop;
  for (double g : c.test.gaps_m) {
    for (double L : {10.0, 20.0, 30.0}) evc.insert({g, L, 0.0});
    for (double L : {10.0, 20.0}) coop.insert({g, L, 0.0});
  }
  EXPECT_EQ(unavoidable(cells, Table::kEgoVsConstant), evc);
  EXPECT_EQ(unavoidable(cells, Table::kCooperative), coop);
}

// three_vehicle, gap 5 m: R's TIV is 5 / 25 = 0.2 s < 0.8 s, so R brakes at -5 from the first
// step (until its TIV reaches 0.8 s after 18 steps); F has no leader and keeps 25 m/s.
// R's front: x_R(t) = -L - d + 25 t - 2.5 t^2; F's front: x_F(t) = -L - d + 10 + 25 t.
TEST(OracleThreeVehicle, GapFiveByHand) {
  const auto c = scene("three_vehicle");
  // L = 10, d = 0: the ego braking moves exactly like R (same start speed, same -5), so R's front
  // stays level with the ego's; accelerating, x_R(0.3881) = -0.68 (overlap 4.32). F's rear is
  // past 4.7 m: R is in the way at every crossing time. Cooperatively the two can separate by at
  // most (4 + 5) T^2 / 2 = 0.78 m: unavoidable in both tables.
  auto s = solve(c, 5, 10, 0);
  EXPECT_TRUE(s.ego_vs_constant.unavoidable);
  EXPECT_TRUE(s.cooperative.unavoidable);
  // L = 10, d = 10: at a = 0, x_F(0.4) = 0: F covers the ego's body exactly. Ahead of F needs
  // x_F(T) <= -5 (T <= 0.2 s), behind F needs x_F(T) - 5 >= 0 (T >= 0.6 s); extremes move F by
  // at most 0.44 m: unavoidable in both.
  s = solve(c, 5, 10, 10);
  EXPECT_TRUE(s.ego_vs_constant.unavoidable);
  EXPECT_TRUE(s.cooperative.unavoidable);
  // L = 10, d = 5: at a = 0 the ego crosses at 0.4 s (step 4) with F's rear exactly at the goal
  // line (x_F(0.4) = 5) and R's front at x_R(0.4) = -5.4, 0.4 m behind its rear: it fits.
  s = solve(c, 5, 10, 5);
  EXPECT_FALSE(s.ego_vs_constant.unavoidable);
  EXPECT_EQ(s.ego_vs_constant.outcome, Outcome::kSuccess);
  // L = 10, d = -5: R's rear starts level with the ego's front; braking like R keeps it so, and
  // the ego merges touching R's rear.
  s = solve(c, 5, 10, -5);
  EXPECT_FALSE(s.ego_vs_constant.unavoidable);
  // L = 30, d = 0: accelerating, the ego crosses at 1.1026 s; R has braked to
  // x_R = -30 + 27.57 - 3.04 = -5.47 (0.47 m behind the ego's rear) and F's rear is at 2.57 m.
  s = solve(c, 5, 30, 0);
  EXPECT_FALSE(s.ego_vs_constant.unavoidable);
  EXPECT_EQ(s.ego_vs_constant.outcome, Outcome::kSuccess);
  EXPECT_NEAR(s.ego_vs_constant.margin_m, 0.472, 0.01);
  // L = 30, d = 10: F's front is at x_F(T) = -30 + 25 T. Ahead of F needs T <= 1.0 s (earliest
  // 1.1026); behind F needs 25 T - 35 >= 0, T >= 1.4 s (latest 1.3944, F's rear then 0.14 m past
  // the line): unavoidable against constant traffic. Cooperatively F accelerates: its rear is at
  // -0.14 + 2 * 1.3944^2 = 3.75 m when the braking ego crosses.
  s = solve(c, 5, 30, 10);
  EXPECT_TRUE(s.ego_vs_constant.unavoidable);
  EXPECT_FALSE(s.cooperative.unavoidable);
}

// Cells in which every merge controller exceeds the cooperative table. At gaps >= 25 m R's TIV
// is >= 1 s > 0.8 s, so constant traffic keeps 25 m/s. L = 30, d = 0: as in two_vehicle the
// ego's offset to R at its crossing is rel in [-4.86, 2.43] (F, 30 m or more ahead of R, is out
// of reach): the constant episode is a collision whatever the ego does. Cooperatively R
// accelerates while the ego brakes (rel = -8.75): avoidable. Gap 15, L = 30, d = 20 is the
// same against F (rel to F in [-4.86, 2.43]; F accelerating opens it). So the issue's "zero
// cells of excess over the cooperative ideal at gaps >= 15 m" is out of reach by construction.
TEST(OracleThreeVehicle, CellsNoControllerKeepsWithinTheCooperativeTable) {
  const auto c = scene("three_vehicle");
  for (const Cell& cell : {Cell{15, 30, 20}, Cell{25, 30, 0}, Cell{50, 30, 0}, Cell{100, 30, 0}}) {
    const auto [g, L, d] = cell;
    const auto s = solve(c, g, L, d);
    EXPECT_TRUE(s.ego_vs_constant.unavoidable) << g << " " << L << " " << d;
    EXPECT_FALSE(s.cooperative.unavoidable) << g << " " << L << " " << d;
  }
  // L = 40, d = 0 is not such a cell: braking crosses at 2 s with rel = -10
  EXPECT_FALSE(solve(c, 25, 40, 0).ego_vs_constant.unavoidable);
}

// Against one random episode the ego's outcome depends only on its crossing time (the episode
// ends there; the bodies at the crossing are what counts), and the crossing time moves
// continuously with a constant a. So a fine sweep of constant plans, each a whole episode,
// finds an avoiding plan exactly when the search does.
TEST(Oracle, RandomEpisodeVerdictAgreesWithAFineSweepOfWholeEpisodes) {
  const auto c = scene("three_vehicle");
  Oracle o(c);
  int unavoidable = 0, n = 0;
  for (const Cell& cell : {Cell{15, 30, 0}, Cell{15, 40, 0}, Cell{15, 50, 15}, Cell{25, 30, 0},
                           Cell{5, 20, 5}, Cell{10, 60, -10}}) {
    const auto [g, L, d] = cell;
    const auto sc = scenario::test_scenario(c, GridCell{g, L, d}, config::TrafficPolicy::kRandom);
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      const Verdict v = o.solve_random_episode(sc, seed);
      Drivers drivers;
      drivers.by_slot = {Driver::fixed(0.0), Driver::random(), Driver::random()};
      drivers.seed = seed;
      bool any = false;
      for (int k = -500; k <= 400 && !any; ++k) {
        drivers.by_slot[0] = Driver::fixed(k * 0.01);
        any = run_episode(c, sc, drivers).outcome != Outcome::kCollision;
      }
      EXPECT_EQ(v.unavoidable, !any) << g << " " << L << " " << d << " seed " << seed;
      // the verdict's plan, as a whole episode, ends as the verdict says
      drivers.by_slot[0] = Driver::follow(v.ego);
      const auto r = run_episode(c, sc, drivers);
      EXPECT_EQ(r.outcome, v.outcome);
      EXPECT_EQ(r.steps, v.steps);
      unavoidable += v.unavoidable;
      ++n;
    }
  }
  EXPECT_GT(unavoidable, 0);  // both kinds of episode were exercised
  EXPECT_LT(unavoidable, n);
}

// The causal reference (best_shared_plan): one plan for all of a cell's random episodes. Its
// count, re-counted on whole episodes, is what it says; it never beats the clairvoyant count; and
// no constant plan of the strategy grid nor any episode's own clairvoyant plan does better over
// the same episodes. In some cells no single plan serves every draw, so the two references differ.
TEST(Oracle, SharedPlanIsTheBestSinglePlanAndNeverBeatsClairvoyance) {
  const auto c = scene("three_vehicle");
  Oracle o(c);
  int differ = 0;
  for (const Cell& cell : {Cell{15, 30, 0}, Cell{15, 50, 15}, Cell{25, 30, 0}, Cell{5, 10, 5},
                           Cell{5, 20, 5}, Cell{5, 40, 10}, Cell{10, 60, -10}}) {
    const auto [g, L, d] = cell;
    const auto sc = scenario::test_scenario(c, GridCell{g, L, d}, config::TrafficPolicy::kRandom);
    const std::vector<uint64_t> seeds{11, 12, 13, 14, 15, 16, 17, 18};
    const SharedPlan p = o.best_shared_plan(sc, seeds);
    auto collisions = [&](const Plan& plan) {
      int k = 0;
      for (uint64_t seed : seeds) {
        Drivers drivers;
        drivers.by_slot = {Driver::follow(plan), Driver::random(), Driver::random()};
        drivers.seed = seed;
        k += run_episode(c, sc, drivers).outcome == Outcome::kCollision;
      }
      return k;
    };
    const std::string where = std::to_string(g) + " " + std::to_string(L) + " " + std::to_string(d);
    int clairvoyant = 0;
    for (uint64_t seed : seeds) {
      const Verdict v = o.solve_random_episode(sc, seed);
      clairvoyant += v.unavoidable;
      EXPECT_GE(collisions(v.ego), p.collisions) << where << " seed " << seed;
    }
    EXPECT_EQ(p.unavoidable, clairvoyant) << where;
    EXPECT_GE(p.collisions, p.unavoidable) << where;
    EXPECT_EQ(collisions(p.ego), p.collisions) << where << ", plan " << p.ego.describe();
    for (int k = -50; k <= 40; ++k)
      EXPECT_GE(collisions(Plan::constant(k * 0.1)), p.collisions) << where << " a " << k * 0.1;
    differ += p.collisions > p.unavoidable;
  }
  EXPECT_GT(differ, 0);
}

// The closed-loop reference (replan_episode) is causal: reseeding the episode's own traffic from
// step T on changes none of the decisions made up to T, so the first T + 5 steps (the decision at
// T commits 5) are the same. It never beats clairvoyance, and its plan, as a whole episode, ends
// as it says.
TEST(Oracle, ReplanningDecidesOnlyFromThePastAndNeverBeatsClairvoyance) {
  const auto c = scene("three_vehicle");
  Oracle o(c);
  int compared = 0, changed_later = 0, collisions = 0;
  for (const Cell& cell :
       {Cell{5, 40, 10}, Cell{5, 20, 5}, Cell{15, 50, 15}, Cell{10, 60, -10}, Cell{5, 100, 0}}) {
    const auto [g, L, d] = cell;
    const auto sc = scenario::test_scenario(c, GridCell{g, L, d}, config::TrafficPolicy::kRandom);
    for (uint64_t seed = 21; seed <= 26; ++seed) {
      const std::string where = std::to_string(g) + " " + std::to_string(L) + " " +
                                std::to_string(d) + " seed " + std::to_string(seed);
      const Verdict v = o.replan_episode(sc, seed);
      const Verdict clairvoyant = o.solve_random_episode(sc, seed);
      EXPECT_TRUE(!clairvoyant.unavoidable || v.unavoidable) << where;
      collisions += v.unavoidable;
      Drivers whole = Oracle::random_drivers(sc, seed);
      whole.by_slot[0] = Driver::follow(v.ego);
      const auto r = run_episode(c, sc, whole);
      EXPECT_EQ(r.outcome, v.outcome) << where;
      EXPECT_EQ(r.steps, v.steps) << where;
      for (int T : {0, 5, 10}) {
        Drivers other = Oracle::random_drivers(sc, seed);
        other.reseeds.push_back({T, seed + 1000});
        const Verdict w = o.replan_episode(sc, other, 5, 10);
        const int n_same = std::min({T + 5, v.steps, w.steps});
        for (int n = 0; n < n_same; ++n)
          EXPECT_EQ(v.ego.accel(n), w.ego.accel(n))
              << where << " reseeded at " << T << ", step " << n;
        compared += n_same;
        bool later = v.outcome != w.outcome || v.steps != w.steps;
        for (int n = n_same; n < std::min(v.steps, w.steps) && !later; ++n)
          later = v.ego.accel(n) != w.ego.accel(n);
        changed_later += later;
      }
    }
  }
  EXPECT_GT(compared, 0);
  EXPECT_GT(changed_later, 0);  // the reseeded futures did change what came after
  EXPECT_GT(collisions, 0);
}

// test.replan_every_steps and test.replan_futures set the reference's period and futures (the
// defaults are 5 and 10), and they change its decisions.
TEST(Oracle, ReplanningReadsItsPeriodAndFuturesFromTheConfig) {
  auto c = scene("three_vehicle");
  EXPECT_EQ(c.test.replan_every_steps, 5);
  EXPECT_EQ(c.test.replan_futures, 10);
  Oracle by_default(c);
  c.test.replan_every_steps = 2;
  c.test.replan_futures = 3;
  Oracle set(c);
  int differ = 0;
  for (const Cell& cell : {Cell{5, 40, 10}, Cell{5, 20, 5}, Cell{10, 60, -10}}) {
    const auto [g, L, d] = cell;
    const auto sc = scenario::test_scenario(c, GridCell{g, L, d}, config::TrafficPolicy::kRandom);
    for (uint64_t seed = 21; seed <= 24; ++seed) {
      const Drivers truth = Oracle::random_drivers(sc, seed);
      const Verdict v5 = by_default.replan_episode(sc, seed);
      EXPECT_EQ(v5, by_default.replan_episode(sc, truth, 5, 10));
      const Verdict v2 = set.replan_episode(sc, seed);
      EXPECT_EQ(v2, set.replan_episode(sc, truth, 2, 3));
      differ += !(v2 == v5);
    }
  }
  EXPECT_GT(differ, 0);
}

// The same in the full scene, where the front merge vehicle replans too, first.
TEST(OracleFullScene, ReplanningDecidesOnlyFromThePast) {
  const auto c = scene("full_scene");
  Oracle o(c);
  int compared = 0;
  for (const Cell& cell : {Cell{15, 50, 0}, Cell{5, 30, 10}, Cell{5, 20, 0}, Cell{5, 40, -5},
                           Cell{10, 30, 0}, Cell{5, 60, 5}}) {
    const auto [g, L, d] = cell;
    const auto sc = scenario::test_scenario(c, GridCell{g, L, d}, config::TrafficPolicy::kRandom);
    for (uint64_t seed = 21; seed <= 24; ++seed) {
      const std::string where = std::to_string(g) + " " + std::to_string(L) + " " +
                                std::to_string(d) + " seed " + std::to_string(seed);
      const Verdict v = o.replan_episode(sc, seed);
      ASSERT_TRUE(v.front_merge.has_value()) << where;
      Drivers whole = Oracle::random_drivers(sc, seed);
      whole.by_slot[0] = Driver::follow(v.ego);
      whole.by_slot[1] = Driver::follow(*v.front_merge);
      const auto r = run_episode(c, sc, whole);
      EXPECT_EQ(r.outcome, v.outcome) << where;
      EXPECT_EQ(r.steps, v.steps) << where;
      for (int T : {0, 5}) {
        Drivers other = Oracle::random_drivers(sc, seed);
        other.reseeds.push_back({T, seed + 1000});
        const Verdict w = o.replan_episode(sc, other, 5, 10);
        const int n_same = std::min({T + 5, v.steps, w.steps});
        for (int n = 0; n < n_same; ++n) {
          EXPECT_EQ(v.ego.accel(n), w.ego.accel(n)) << where << " reseeded at " << T;
          EXPECT_EQ(v.front_merge->accel(n), w.front_merge->accel(n)) << where << " at " << T;
        }
        compared += n_same;
      }
    }
  }
  EXPECT_GT(compared, 0);
}

TEST(Oracle, CooperativeAvoidsWhateverTheEgoAvoidsAgainstConstantTraffic) {
  for (const char* name : {"two_vehicle", "three_vehicle"}) {
    const auto cells = solve_grid(scene(name));
    const auto evc = unavoidable(cells, Table::kEgoVsConstant);
    for (const auto& cell : unavoidable(cells, Table::kCooperative)) {
      EXPECT_TRUE(evc.count(cell))
          << name << ": cooperative-unavoidable cell avoidable against constant traffic";
    }
    // the tables are not trivial
    EXPECT_FALSE(evc.empty()) << name;
    EXPECT_LT(evc.size(), cells.size() / 4) << name;
  }
}

// An under-powered ego (test.ego_limits_mps2): its plans stay inside its own limits, and with
// fewer plans to choose from no cell of either table becomes avoidable that was not before.
// Against constant traffic some become unavoidable (the table is not simply the scene's); in the
// cooperative table traffic makes room for it in the same cells as for a full-power ego.
TEST(Oracle, AnUnderPoweredEgoPlansWithinItsLimitsAndAvoidsNoMore) {
  const auto full = scene("three_vehicle");
  auto weak = full;
  weak.test.ego_limits_mps2 = {-3.0, 2.0};
  const auto strong_cells = solve_grid(full);
  const auto weak_cells = solve_grid(weak);
  ASSERT_EQ(strong_cells.size(), weak_cells.size());
  for (const auto& s : weak_cells) {
    for (const Plan& p : {s.ego_vs_constant.ego, s.cooperative.ego}) {
      EXPECT_GE(std::min(p.a1_mps2, p.a2_mps2), -3.0) << p.describe();
      EXPECT_LE(std::max(p.a1_mps2, p.a2_mps2), 2.0) << p.describe();
    }
  }
  for (Table t : {Table::kEgoVsConstant, Table::kCooperative}) {
    const auto strong = unavoidable(strong_cells, t), weakened = unavoidable(weak_cells, t);
    for (const auto& cell : strong) EXPECT_TRUE(weakened.count(cell)) << to_string(t);
    if (t == Table::kEgoVsConstant) {
      EXPECT_GT(weakened.size(), strong.size());
    }
  }
}

// Every avoiding verdict's strategy, run as one whole episode with every vehicle in the scene
// all along (no shortcut), ends as the verdict says; for ego_vs_constant with the constant rule.
TEST(Oracle, ChosenStrategiesReplayAsWholeEpisodes) {
  const auto c = scene("three_vehicle");
  for (const auto& s : solve_grid(c)) {
    const auto sc = scenario::test_scenario(c, s.cell, config::TrafficPolicy::kConstant);
    Drivers d;
    d.by_slot.assign(sc.vehicles.size(), Driver::constant_rule());
    d.by_slot[0] = Driver::follow(s.ego_vs_constant.ego);
    const auto r = run_episode(c, sc, d);
    EXPECT_EQ(r.outcome, s.ego_vs_constant.outcome);
    EXPECT_EQ(r.steps, s.ego_vs_constant.steps);
    EXPECT_EQ(s.ego_vs_constant.unavoidable, r.outcome == Outcome::kCollision);
  }
}

// Against constant-rule traffic nothing but the ego collides in the small scenes, so "every
// strategy collides" there means "every strategy ends in a collision involving the ego".
TEST(Oracle, ConstantTrafficNeverCollidesOnItsOwnInSmallScenes) {
  for (const char* name : {"two_vehicle", "three_vehicle"}) {
    const auto c = scene(name);
    for (const auto& cell : scenario::test_grid(c.test)) {
      auto sc = scenario::test_scenario(c, cell, config::TrafficPolicy::kConstant);
      Drivers d;
      d.by_slot.assign(sc.vehicles.size(), Driver::constant_rule());
      d.by_slot[0] = Driver::fixed(c.scene.limits.a_min_mps2);
      Rollout r(c, sc, d, /*include_ego=*/false);
      while (!r.done()) r.step();
      EXPECT_EQ(r.outcome(), Outcome::kStall)
          << name << " gap " << cell.gap_m << " d " << cell.differential_m;
    }
  }
}

TEST(Oracle, RefinementOnlyAddsAvoidableCells) {
  const auto c = scene("three_vehicle");
  SearchOptions coarse;
  coarse.refine_iterations = 0;
  coarse.ego.accel_step_mps2 = 0.5;
  const auto without = unavoidable(solve_grid(c, coarse), Table::kEgoVsConstant);
  SearchOptions refined = coarse;
  refined.refine_iterations = 60;
  const auto with = unavoidable(solve_grid(c, refined), Table::kEgoVsConstant);
  for (const auto& cell : with) EXPECT_TRUE(without.count(cell));
  // and the full default search is at least as good as the coarse one
  for (const auto& cell : unavoidable(solve_grid(c), Table::kEgoVsConstant))
    EXPECT_TRUE(with.count(cell));
}

// The full scene judges plans on the vehicles near the ego; the full snapshots give the same
// verdicts (a reduced grid keeps this quick).
TEST(OracleFullScene, LocalJudgementEqualsFullSnapshots) {
  auto c = scene("full_scene");
  c.test.gaps_m = {5, 25};
  c.test.ramp_lengths_m = {10, 30, 70, 150};
  c.test.differentials_m = {-15, 0, 10};
  SearchOptions full;
  full.local_judge = false;
  const auto a = solve_grid(c);
  const auto b = solve_grid(c, full);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].ego_vs_constant, b[i].ego_vs_constant) << i;
    EXPECT_EQ(a[i].cooperative, b[i].cooperative) << i;
    if (a[i].cooperative.unavoidable) {
      EXPECT_TRUE(a[i].ego_vs_constant.unavoidable) << i;
    }
  }
}

TEST(OracleFullScene, FrontMergeVehicleActsAndTheStreamRegenerates) {
  const auto c = scene("full_scene");
  // L = 150, gap 25: the front merge vehicle starts on the ramp, and a whole episode is long
  // enough for the stream to insert vehicles upstream
  const auto s = solve(c, 25, 150, 0);
  ASSERT_TRUE(s.ego_vs_constant.front_merge.has_value());
  EXPECT_FALSE(s.ego_vs_constant.unavoidable);
  const auto sc =
      scenario::test_scenario(c, GridCell{25, 150, 0}, config::TrafficPolicy::kConstant);
  Drivers d;
  d.by_slot.assign(sc.vehicles.size(), Driver::constant_rule());
  d.by_slot[0] = Driver::fixed(c.scene.limits.a_min_mps2);
  d.by_slot[1] = Driver::fixed(c.scene.limits.a_min_mps2);
  Rollout r(c, sc, d);
  while (!r.done()) r.step();
  EXPECT_EQ(r.outcome(), Outcome::kStall);
  EXPECT_GT(r.num_slots(), int(sc.vehicles.size()));
}

// The batch constant rule brakes exactly when TivConstant does, ties and standstill included.
TEST(Rollout, BatchConstantRuleEqualsTivConstant) {
  const Limits lim;
  policy::TivConstant rule(lim);
  Rng rng(11);
  const observation::Observation obs;
  for (int trial = 0; trial < 300; ++trial) {
    scenario::TrafficSnapshot snap;
    std::vector<scenario::VehicleSpec> specs;
    const int n = 2 + int(uniform_index(rng, 20));
    for (int i = 0; i < n; ++i) {
      scenario::VehicleState v;
      v.slot = i;
      v.role = i == 0 ? scenario::Role::kEgo : scenario::Role::kTraffic;
      v.lane = i == 0 || uniform01(rng) < 0.1 ? scenario::LaneGroup::kRamp
                                              : scenario::LaneGroup::kTraffic;
      v.x_m = std::round(uniform(rng, -60, 60) * 2.0) / 2.0;  // half metres: many ties
      v.speed_mps = uniform01(rng) < 0.15 ? 0.0 : std::round(uniform(rng, 0, 30));
      v.length_m = 5.0;
      snap.vehicles.push_back(v);
      scenario::VehicleSpec s;
      s.tiv_threshold_s = uniform01(rng) < 0.5 ? 0.8 : uniform(rng, 0.5, 2.5);
      specs.push_back(s);
    }
    std::vector<char> brakes;
    constant_rule_brakes(snap, specs, brakes);
    for (int i = 0; i < n; ++i) {
      const double a = rule.act({obs, snap, snap.vehicles[size_t(i)], specs[size_t(i)], 0}, rng);
      EXPECT_EQ(brakes[size_t(i)] != 0, a < 0.0) << "trial " << trial << " vehicle " << i;
    }
  }
}

TEST(Strategies, ConstantGridBangBangAndStop) {
  const Limits lim;
  const auto plans = merge_strategies(lim, 300, StrategyOptions{});
  // 0 first (the gentlest), the bounds and exact decimals on the grid
  EXPECT_EQ(plans.front(), Plan::constant(0.0));
  int constants = 0, bang = 0;
  bool has_min = false, has_max = false, has_tenth = false;
  for (const Plan& p : plans) {
    if (p.is_constant()) {
      ++constants;
      has_min |= p.a1_mps2 == -5.0;  // brake to a stop
      has_max |= p.a1_mps2 == 4.0;
      has_tenth |= p.a1_mps2 == 0.3;
    } else {
      ++bang;
      EXPECT_NE(p.a1_mps2, p.a2_mps2);
    }
  }
  EXPECT_EQ(constants, 91);  // -5.0, -4.9, ..., 4.0
  EXPECT_EQ(bang, 6 * 299);  // 6 ordered pairs of {-5, 0, 4}, switch steps 1..299
  EXPECT_TRUE(has_min && has_max && has_tenth);
  EXPECT_EQ(Plan::bang_bang(-5, 3, 4).accel(2), -5.0);
  EXPECT_EQ(Plan::bang_bang(-5, 3, 4).accel(3), 4.0);
}

}  // namespace
}  // namespace rampmerge::ideal
