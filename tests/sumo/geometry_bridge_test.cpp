// x on every shipped geometry and a generated one: a vehicle placed L before the goal reads
// gap_to_goal = L, SUMO's own route distance agrees, and constant-speed vehicles merge in the step
// kinematics predicts. SUMO-driven background traffic stays out of the bridge's lanes.
#include <gtest/gtest.h>

#include <libsumo/libsumo.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "env/runner.hpp"
#include "geometry/geometry_sumo_world.hpp"
#include "observation/observation.hpp"
#include "policy/policy.hpp"

namespace rampmerge::sumo {
namespace {

using scenario::LaneGroup;
using scenario::Role;
using scenario::VehicleSpec;
using testing::GeometryWorld;

VehicleSpec spec(Role role, double x, double v, double len = 5.0) {
  VehicleSpec s;
  s.role = role;
  s.lane = role == Role::kTraffic ? LaneGroup::kTraffic : LaneGroup::kRamp;
  s.x_m = x;
  s.speed_mps = v;
  s.length_m = len;
  return s;
}

// SUMO's own distance along the vehicle's route to `pos` on `lane`'s edge (junction lanes
// included): the bridge's x is never consulted.
double sumo_distance_to(const std::string& vehicle, const std::string& lane, double pos) {
  return libsumo::Vehicle::getDrivingDistance(vehicle, libsumo::Lane::getEdgeID(lane), pos);
}

int index_of(const std::vector<std::string_view>& names, std::string_view name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : int(it - names.begin());
}

class EveryGeometry : public ::testing::TestWithParam<std::string> {
 protected:
  config::Config config() const { return testing::config_on(testing::geometry_dir(GetParam())); }
};

TEST_P(EveryGeometry, VehiclePlacedLBeforeTheGoalReadsGapToGoalL) {
  GeometryWorld w(config());
  const auto& g = w.geometry;
  const double ramp = -w.bridge->layout().ramp_start_x();
  ASSERT_GE(ramp, 150.0) << "the ramp must hold the largest L of the grid";
  const int gap_to_goal = index_of(observation::merge_names(w.config.scene.kind), "gap_to_goal_m");
  ASSERT_GE(gap_to_goal, 0);
  for (double L : {10.0, 25.0, 37.5, 75.5, 100.0, 123.4, 150.0, ramp - 0.5}) {
    SCOPED_TRACE("L = " + std::to_string(L));
    w.bridge->begin_episode();
    const double x_ref = -L - 7.0;
    w.bridge->insert(0, spec(Role::kEgo, -L, 25.0));
    w.bridge->insert(1, spec(Role::kTraffic, x_ref, 25.0));
    w.bridge->insert(2, spec(Role::kTraffic, x_ref + 60.0, 25.0));
    scenario::TrafficSnapshot s;
    w.bridge->read(s);
    ASSERT_EQ(s.vehicles.size(), 3u);
    const auto& ego = s.vehicles[0];
    EXPECT_NEAR(ego.x_m, -L, 1e-9);
    EXPECT_EQ(ego.lane, LaneGroup::kRamp);
    // the observation's raw gap to goal, before clipping to its range [-160, 150]
    const auto obs = observation::observe_merge(w.config.scene.kind, s, ego);
    EXPECT_NEAR(obs.raw[size_t(gap_to_goal)], L, 1e-9);
    // SUMO measures the same distance along the ramp route to the goal line
    EXPECT_NEAR(sumo_distance_to(w.bridge->vehicle_id(0), g.goal_lane, g.goal_pos_m), L, 1e-6);
    for (int slot : {1, 2}) {
      const double x = s.vehicles[size_t(slot)].x_m;
      EXPECT_NEAR(x, slot == 1 ? x_ref : x_ref + 60.0, 1e-9);
      if (x < 0.0) {
        EXPECT_NEAR(sumo_distance_to(w.bridge->vehicle_id(slot), g.merge_target_lane, g.goal_pos_m),
                    -x, 1e-6);
      }
    }
  }
}

TEST_P(EveryGeometry, ConstantSpeedEgoMergesInStepCeilLOverVdt) {
  auto c = config();
  c.scene.kind = config::SceneKind::kTwoVehicle;
  GeometryWorld w(c);
  const double dt = c.scene.limits.dt_s;
  // (L, v): exact hits of the goal line at a step's end (L / (v dt) an integer) and others
  for (const auto& [L, v] : std::vector<std::pair<double, double>>{{150.0, 25.0},
                                                                   {100.0, 40.0},
                                                                   {60.0, 20.0},
                                                                   {75.5, 20.0},
                                                                   {37.0, 23.0},
                                                                   {10.0, 30.0},
                                                                   {143.25, 25.0}}) {
    SCOPED_TRACE("L = " + std::to_string(L) + ", v = " + std::to_string(v));
    scenario::Scenario sc;
    sc.kind = c.scene.kind;
    sc.ramp_length_m = L;
    // the traffic vehicle drives at the same speed far behind: nothing to collide with
    sc.vehicles = {spec(Role::kEgo, -L, v), spec(Role::kTraffic, -L - 300.0, v)};
    w.env->reset(sc, 1);
    const int expected = int(std::ceil(L / (v * dt)));
    const std::vector<double> a = {0.0, 0.0};
    int merged_at = -1;
    while (!w.env->done()) {
      w.env->step(a);
      const auto& ego = *w.env->snapshot().find(0);
      const int k = w.env->steps();
      EXPECT_NEAR(ego.x_m, -L + k * v * dt, 1e-9) << "step " << k;
      if (ego.lane == LaneGroup::kTraffic && merged_at < 0) merged_at = k;
    }
    EXPECT_EQ(merged_at, expected);
    EXPECT_EQ(w.env->steps(), expected);
    EXPECT_EQ(w.env->outcome(), reward::Outcome::kSuccess);
  }
}

TEST_P(EveryGeometry, ConstantSpeedTrafficCrossesTheGoalLineWhenKinematicsSays) {
  GeometryWorld w(config());
  const double dt = w.config.scene.limits.dt_s;
  w.bridge->begin_episode();
  // from far upstream, through every junction of the traffic path, to past the goal line
  const double x0 = w.bridge->layout().traffic_start_x() + 10.0;
  const double v = 40.0;  // 4 m per step, exact
  w.bridge->insert(0, spec(Role::kTraffic, x0, v));
  scenario::TrafficSnapshot s;
  const int crossing = int(std::ceil(-x0 / (v * dt)));
  for (int k = 1; k <= crossing + 5; ++k) {
    w.bridge->command_speed(0, v);
    w.bridge->step(s);
    ASSERT_EQ(s.vehicles.size(), 1u);
    EXPECT_NEAR(s.vehicles[0].x_m, x0 + k * v * dt, 1e-9) << "step " << k;
    EXPECT_EQ(s.vehicles[0].x_m >= 0.0, k >= crossing) << "step " << k;
  }
}

std::string name_of(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

INSTANTIATE_TEST_SUITE_P(Geometry, EveryGeometry,
                         ::testing::Values("taper", "taper_2lane", "parallel", "curved",
                                           "generated"),
                         name_of);

// The vehicles SUMO has that are not the episode's (the network's background traffic): id, lane.
std::vector<std::pair<std::string, std::string>> background(const Bridge& b, int slots) {
  std::set<std::string> episode;
  for (int slot = 0; slot < slots; ++slot) {
    if (b.present(slot)) episode.insert(b.vehicle_id(slot));
  }
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& id : libsumo::Vehicle::getIDList()) {
    if (!episode.count(id)) out.push_back({id, libsumo::Vehicle::getLaneID(id)});
  }
  return out;
}

class BackgroundTraffic : public ::testing::TestWithParam<std::string> {};

// SUMO-driven vehicles in the other highway lanes never enter the ramp or traffic lanes, the
// bridge reads only its own vehicles, and episodes run as they do without them.
TEST_P(BackgroundTraffic, StaysOutOfTheBridgesLanesAndNothingBreaks) {
  auto c = testing::config_on(testing::geometry_dir(GetParam()));
  c.sampling.traffic_policies = {config::TrafficPolicy::kConstant, config::TrafficPolicy::kRandom};
  GeometryWorld w(c);
  ASSERT_FALSE(w.geometry.route_files.empty());
  std::set<std::string> ours;
  for (const auto& s : w.bridge->layout().ramp) ours.insert(s.id);
  for (const auto& s : w.bridge->layout().traffic) ours.insert(s.id);

  // let the flows fill the highway first
  for (int i = 0; i < 600; ++i) w.session->step();
  ASSERT_GT(background(*w.bridge, 0).size(), 10u);

  auto ego = policy::make_fixed_ego_policy("random", c.scene.limits);
  auto constant = policy::make_traffic_policy(config::TrafficPolicy::kConstant, c.scene.limits);
  auto random = policy::make_traffic_policy(config::TrafficPolicy::kRandom, c.scene.limits);
  struct Watch : env::StepObserver {
    Bridge* bridge = nullptr;
    const std::set<std::string>* ours = nullptr;
    size_t seen = 0, steps = 0;
    std::set<std::string> ids;
    void on_step(const env::MergeEnv& e, std::span<const double>) override {
      ++steps;
      // the snapshot holds the episode's vehicles only
      EXPECT_LE(e.snapshot().vehicles.size(), size_t(e.num_slots()));
      for (const auto& v : e.snapshot().vehicles) EXPECT_LT(v.slot, e.num_slots());
      for (const auto& [id, lane] : background(*bridge, e.num_slots())) {
        ++seen;
        ids.insert(id);
        EXPECT_EQ(ours->count(lane), 0u) << "background vehicle " << id << " on " << lane;
      }
      for (const auto& col : bridge->sumo_collisions()) {
        EXPECT_GE(col.collider_slot, 0) << "a background vehicle collided";
        EXPECT_GE(col.victim_slot, 0) << "a background vehicle was hit";
      }
    }
  } watch;
  watch.ours = &ours;
  watch.bridge = w.bridge.get();
  env::Controllers ctl;
  ctl.merge = ego.get();
  ctl.traffic = {constant.get(), random.get(), nullptr};
  env::EpisodeRunner runner;
  int ended = 0;
  for (int i = 0; i < 300; ++i) {
    Rng draw(derive_seed(7, "scenario", uint64_t(i)));
    const auto st = runner.run(*w.env, scenario::sample_training_scenario(c, draw),
                               derive_seed(7, "episode", uint64_t(i)), ctl, &watch);
    ended += st.outcome != reward::Outcome::kRunning;
  }
  EXPECT_EQ(ended, 300);
  EXPECT_GT(watch.steps, 3000u);
  EXPECT_GT(watch.seen, 10 * watch.steps);  // background traffic was there all along
  EXPECT_GT(watch.ids.size(), 50u);         // and kept flowing
}

INSTANTIATE_TEST_SUITE_P(Geometry, BackgroundTraffic, ::testing::Values("taper_2lane", "generated"),
                         name_of);

}  // namespace
}  // namespace rampmerge::sumo
