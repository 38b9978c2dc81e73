#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "ideal/plan.hpp"
#include "ideal/rollout.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::ideal {

// The two ideal tables of docs/model.md §8.
enum class Table { kCooperative, kEgoVsConstant };
std::string_view to_string(Table t);

// How wide the search is. The defaults are what README documents.
struct SearchOptions {
  StrategyOptions ego;          // the ego's plans
  StrategyOptions front_merge;  // full scene: the front merge vehicle's plans (each one costs a
                                // simulation of the whole stream, so coarser by default)
  // Between two neighbouring constant plans that hit different vehicles, bisect on a for a free
  // window narrower than the grid (cells that are still unavoidable after the grid only).
  int refine_iterations = 60;
  // Stop the ego-vs-constant search at a success with at least this clearance (m).
  double good_margin_m = 1.0;
  // In long streams, judge an ego plan on the vehicles near the ego only (same outcome, see
  // Oracle::judge); off: always on the full snapshots (tests compare the two).
  bool local_judge = true;

  SearchOptions() {
    front_merge.accel_step_mps2 = 1.0;
    front_merge.switch_stride = 2;
    front_merge.max_switch_step = 60;
  }
};

// The traffic's side of a joint strategy, for the cooperative table.
struct TrafficStrategy {
  std::string name;  // "constant rule", "R=-5 F=4", "split 3 (ahead +4, behind -5)", ...
  Drivers drivers;   // the traffic entries (merge vehicles' entries are overwritten)
};

// The best the merge vehicles found for one table of one cell.
struct Verdict {
  bool unavoidable = true;  // no strategy of the search ends without a merge collision
  Outcome outcome = Outcome::kCollision;  // of the chosen strategy
  int steps = 0;                          // episode length under the chosen strategy
  double margin_m = 0.0;                  // smallest clearance of the ego under it (m)
  Plan ego;                               // the chosen ego plan
  std::optional<Plan> front_merge;        // full scene: the chosen front merge plan
  std::string traffic;                    // the traffic strategy (cooperative)

  bool operator==(const Verdict&) const = default;
};

// One plan pair for every episode of a cell (Oracle::best_shared_plan).
struct SharedPlan {
  Plan ego;
  std::optional<Plan> front_merge;  // full scene, when the front merge vehicle starts on the ramp
  int collisions = 0;               // the pair's merge collisions over the seeds it was chosen on
  int unavoidable = 0;              // of those seeds, the episodes no plan avoids (clairvoyant)
};

// Both tables for one grid cell.
struct CellSolution {
  scenario::GridCell cell;
  Verdict ego_vs_constant;
  Verdict cooperative;

  const Verdict& table(Table t) const {
    return t == Table::kCooperative ? cooperative : ego_vs_constant;
  }
};

// The ideal-table oracle: exhaustive search over the strategy set on the same discrete-time
// kinematics and the same collision code as the SUMO runs, with no SUMO.
//
// The ego and (full scene) the front merge vehicle play open-loop plans from merge_strategies.
// Traffic plays the constant rule (ego_vs_constant), or for the cooperative table also: every
// traffic vehicle at a_min, 0 or a_max (each vehicle on its own in two_vehicle/three_vehicle;
// the whole stream, and the split family "ahead of slot j a_max, the rest a_min" in full_scene).
// A plan fails when a merge vehicle collides (the ego, or the front merge vehicle), exactly the
// collisions the standard test counts; success, a stall or a collision among traffic alone
// (which ends the episode before the ego merges) avoid. Among avoiding
// ego plans the oracle prefers success over stall, then the larger clearance, then the earlier
// (gentler) plan; the plan it returns is re-run through Rollout as a whole episode.
//
// The cell's background (everything but the ego) does not depend on the ego while the ego is on
// the ramp, so each background is simulated once and every ego plan is judged against it by
// calling reward::detect_events on the full snapshots of the step that ends its episode.
class Oracle {
 public:
  explicit Oracle(const config::Config& config, SearchOptions options = {});

  // Solves one cell. Keeps per-ramp-length caches of ego trajectories (hence not const).
  CellSolution solve(const scenario::GridCell& cell);

  // The best the merge vehicles can do against one episode of the test's random traffic, knowing
  // its future: the traffic of `scenario` draws a ~ U[a_min, a_max] from the episode seed exactly
  // as the SUMO episode does (see Drivers), and the ego's plans are searched against that one
  // realization. Every traffic vehicle drives the policy its spec names (Driver::kSpecPolicy), so
  // a mix of constant and random traffic (config::TrafficMix) is solved the same way; reactive
  // traffic is not in the oracle's world (precondition: no reactive vehicle). As in every table, a
  // merge collision fails a plan (a traffic-only collision or a stall avoids), so `unavoidable`
  // says that no merge controller, however good, keeps this episode out of the test's collision
  // count (its plans reach every crossing time; docs).
  Verdict solve_random_episode(const scenario::Scenario& scenario, uint64_t seed);

  // One causal reference against random traffic: the single plan (and, in the full scene, the
  // single front merge plan) with the fewest merge collisions over the episodes of `seeds`, each
  // drawn as solve_random_episode draws it. A controller that knows the cell but not the draws
  // can play it, so, chosen on seeds other than the test's and played on the test's, it is a
  // causal controller's score, where solve_random_episode is clairvoyant. The search: every ego
  // plan of the strategy set (and each episode's clairvoyant plan) against each front merge plan
  // that some episode's clairvoyant verdict chose; it stops early when the pair reaches the
  // clairvoyant count. Precondition as for solve_random_episode.
  SharedPlan best_shared_plan(const scenario::Scenario& scenario,
                              const std::vector<uint64_t>& seeds);

  // A closed-loop causal reference against random traffic: every `every_steps` steps, the ego
  // picks, from its strategy set, the plan with the fewest merge collisions over `futures`
  // (the config's test.replan_every_steps and test.replan_futures) sampled continuations of the
  // traffic (the episode's own draws up to that step, which a controller has seen, then fresh
  // draws; Drivers::reseeds), ties broken by the larger clearance up to good_margin_m, and commits
  // to it until the next decision. The full scene's front merge vehicle decides first, over the
  // same futures: the constant plan of its strategy set with the fewest of its own merge
  // collisions, counted up to 2 s after its crossing (after that it keeps its plan). Returns the
  // episode's whole plans (the committed steps as their prefixes) and how the episode ends against
  // its own draws. Precondition as for solve_random_episode.
  Verdict replan_episode(const scenario::Scenario& scenario, uint64_t seed);
  // The same against given traffic (random_drivers of an episode, possibly reseeded from some
  // step on; its seed seeds the futures). Tests use it to show that the decisions up to a step do
  // not depend on the draws after it.
  Verdict replan_episode(const scenario::Scenario& scenario, const Drivers& truth, int every_steps,
                         int futures);
  // The drivers of one random episode: every traffic vehicle drives its spec's policy.
  static Drivers random_drivers(const scenario::Scenario& sc, uint64_t seed);

  // The traffic strategies of the cooperative table for a scenario (the constant rule first).
  std::vector<TrafficStrategy> traffic_strategies(const scenario::Scenario& scenario) const;

  const config::Config& config() const { return config_; }
  const SearchOptions& options() const { return options_; }

 private:
  // The ego's trajectory under one plan, alone: states[n] after n steps, up to the step in which
  // it crosses the goal line (cross_step) or max_steps.
  struct Track {
    Plan plan;
    std::vector<Motion> states;
    int cross_step = -1;  // the step whose end finds it in the traffic lane, or -1
  };
  struct Background;
  struct Judgement {
    Outcome outcome = Outcome::kRunning;
    int steps = 0;
    double margin_m = 0.0;
    int hit_slot = -1;  // the vehicle the ego hit first (collisions), for refinement
  };

  const std::vector<Track>& tracks_for(double ramp_length_m, const scenario::VehicleSpec& ego);
  // The plan's track under the step rule with `lim` (the ego's own limits, or the scene's).
  Track make_track(const Plan& plan, const scenario::VehicleSpec& v, const Limits& lim) const;
  Judgement judge(Background& bg, const Track& track, const scenario::VehicleSpec& ego);
  // What fails a plan: a merge collision (the ego's, or the front merge vehicle's), exactly what
  // the standard test counts (docs/model.md §6). A collision among traffic alone ends the episode
  // without one, as a stall does.
  static bool avoids(Outcome o) { return o != Outcome::kCollision; }
  // The ego's (and front merge vehicle's) best plan against each traffic strategy in turn.
  // `first_good`: stop at the first success with a good margin (else at the first avoiding plan).
  // `fallback`: the traffic that an unavoidable verdict reports its gentlest plan against.
  Verdict search(const scenario::Scenario& sc, const std::vector<TrafficStrategy>& strategies,
                 bool first_good, const Drivers& fallback);
  Verdict refine(const scenario::Scenario& sc, Background& bg, const std::vector<Track>& tracks,
                 const std::optional<Plan>& front, const std::string& traffic);
  void verify(const scenario::Scenario& sc, const Verdict& v, const Drivers& traffic) const;

  config::Config config_;
  SearchOptions options_;
  // the scene's, with test.ego_limits_mps2 when set (the test clips the ego so)
  Limits ego_limits_;
  std::vector<Plan> ego_plans_;
  std::vector<Plan> front_plans_;
  // by ramp length and initial speed (test.speeds_mps: the grid's speeds share one oracle)
  std::map<std::pair<double, double>, std::vector<Track>> tracks_;
  double local_window_m_ = 0.0;     // see judge()
  TrafficSnapshot before_, after_;  // scratch snapshots for judge()
  reward::StepEvents events_;
};

// Solves every cell of the config's test grid (grid order: gap, ramp length, differential).
std::vector<CellSolution> solve_grid(const config::Config& config,
                                     const SearchOptions& options = {});

}  // namespace rampmerge::ideal
