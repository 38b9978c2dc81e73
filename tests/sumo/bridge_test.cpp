#include "sumo/bridge.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "env/runner.hpp"
#include "policy/policy.hpp"
#include "sanitizer.hpp"
#include "sumo_world.hpp"

namespace rampmerge::sumo {
namespace {

using scenario::LaneGroup;
using scenario::Role;
using scenario::VehicleSpec;

VehicleSpec spec(Role role, double x, double v, double len = 5.0) {
  VehicleSpec s;
  s.role = role;
  s.lane = role == Role::kTraffic ? LaneGroup::kTraffic : LaneGroup::kRamp;
  s.x_m = x;
  s.speed_mps = v;
  s.length_m = len;
  return s;
}

TEST(Bridge, LayoutPutsTheGoalAtZeroFromTheNetworksOwnLengths) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  const auto& L = w.bridge->layout();
  // ramp (100 m) + junction lane + acceleration lane up to the goal (200 m)
  ASSERT_GE(L.ramp.size(), 2u);
  EXPECT_EQ(L.ramp.back().id, "acc_0");
  EXPECT_DOUBLE_EQ(L.ramp.back().x_start_m, -200.0);
  EXPECT_LT(L.ramp_start_x(), -300.0);
  // the traffic lane beside the goal has the same x
  const auto* t = L.locate(true, -10.0);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->id, "acc_1");
  EXPECT_DOUBLE_EQ(t->x_start_m, -200.0);
  EXPECT_LT(L.traffic_start_x(), -1000.0);
  EXPECT_GT(L.traffic_end_x(), 1500.0);
}

TEST(Bridge, VehiclePlacedLBeforeTheGoalReadsMinusL) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  for (double L : {10.0, 75.5, 150.0}) {
    w.bridge->begin_episode();
    w.bridge->insert(0, spec(Role::kEgo, -L, 25.0));
    w.bridge->insert(1, spec(Role::kTraffic, -L - 205.0, 25.0));  // near the upstream junction
    scenario::TrafficSnapshot s;
    w.bridge->read(s);
    ASSERT_EQ(s.vehicles.size(), 2u);
    EXPECT_NEAR(s.vehicles[0].x_m, -L, 1e-9);
    EXPECT_EQ(s.vehicles[0].lane, LaneGroup::kRamp);
    EXPECT_NEAR(s.vehicles[1].x_m, -L - 205.0, 1e-9);
    EXPECT_EQ(s.vehicles[0].speed_mps, 25.0);
  }
}

// SUMO's positions and speeds under commanded accelerations follow the closed-form ballistic
// update, including clipping at v = 0, at v_max and at the action bounds.
TEST(Bridge, CommandedAccelerationMatchesTheBallisticClosedForm) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  const Limits lim = w.config.scene.limits;
  w.bridge->begin_episode();
  w.bridge->insert(0, spec(Role::kTraffic, -900.0, 3.0));
  w.bridge->insert(1, spec(Role::kTraffic, -600.0, 36.0));
  // raw commands: beyond the bounds, braking through zero, accelerating into v_max
  std::vector<std::pair<double, double>> plan;
  for (int i = 0; i < 20; ++i) plan.push_back({-9.0, 9.0});  // clip to -5 / +4, hit 0 / 40
  for (int i = 0; i < 30; ++i) plan.push_back({2.7, -3.3});
  for (int i = 0; i < 30; ++i) plan.push_back({-0.4, 1.1});
  Motion m0{-900.0, 3.0}, m1{-600.0, 36.0};
  scenario::TrafficSnapshot s;
  double worst = 0.0;
  bool hit_zero = false, hit_max = false;
  for (const auto& [a0, a1] : plan) {
    const Motion n0 = advance(m0, a0, lim), n1 = advance(m1, a1, lim);
    w.bridge->command_speed(0, n0.v_mps);
    w.bridge->command_speed(1, n1.v_mps);
    w.bridge->step(s);
    m0 = n0;
    m1 = n1;
    hit_zero |= m0.v_mps == 0.0;
    hit_max |= m1.v_mps == lim.v_max_mps;
    ASSERT_EQ(s.vehicles.size(), 2u);
    worst =
        std::max({worst, std::abs(s.vehicles[0].x_m - m0.x_m), std::abs(s.vehicles[1].x_m - m1.x_m),
                  std::abs(s.vehicles[0].speed_mps - m0.v_mps),
                  std::abs(s.vehicles[1].speed_mps - m1.v_mps)});
  }
  EXPECT_TRUE(hit_zero);
  EXPECT_TRUE(hit_max);
  EXPECT_LT(worst, 1e-6);
}

TEST(Bridge, EgoEntersTheTrafficLaneInTheStepItsFrontCrossesTheGoal) {
  auto c = testing::shipped_config("two_vehicle");
  testing::SumoWorld w(c);
  scenario::Scenario sc;
  sc.kind = config::SceneKind::kTwoVehicle;
  sc.vehicles = {spec(Role::kEgo, -11.3, 23.0), spec(Role::kTraffic, -400.0, 23.0)};
  w.env->reset(sc, 1);
  std::vector<double> a = {1.5, 0.0};
  int crossings = 0;
  while (!w.env->done()) {
    w.env->step(a);
    const auto& before = *w.env->previous().find(0);
    const auto& after = *w.env->snapshot().find(0);
    if (before.x_m < 0.0 && after.x_m >= 0.0) {
      ++crossings;
      EXPECT_EQ(before.lane, LaneGroup::kRamp);
      EXPECT_EQ(after.lane, LaneGroup::kTraffic);
    } else {
      EXPECT_EQ(after.lane, after.x_m >= 0.0 ? LaneGroup::kTraffic : LaneGroup::kRamp);
    }
  }
  EXPECT_EQ(crossings, 1);
  EXPECT_EQ(w.env->outcome(), reward::Outcome::kSuccess);
}

TEST(Bridge, SumoNeverStopsAMergingVehicleAtTheLaneEnd) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  const Limits lim = w.config.scene.limits;
  w.bridge->begin_episode();
  w.bridge->insert(0, spec(Role::kEgo, -8.0, 40.0));  // v_max: 4 m per step
  scenario::TrafficSnapshot s;
  w.bridge->read(s);
  for (int i = 0; i < 40; ++i) {
    const auto& v = s.vehicles[0];
    const double v1 = next_speed(v.speed_mps, 0.0, lim);
    if (v.lane == LaneGroup::kRamp && reaches_goal(v.x_m, v.speed_mps, v1, lim.dt_s))
      w.bridge->request_merge(0);
    w.bridge->command_speed(0, v1);
    w.bridge->step(s);
    ASSERT_EQ(s.vehicles.size(), 1u);
    EXPECT_EQ(s.vehicles[0].speed_mps, 40.0) << "step " << i;
    EXPECT_NEAR(s.vehicles[0].x_m, -8.0 + 4.0 * (i + 1), 1e-9);
  }
  EXPECT_EQ(s.vehicles[0].lane, LaneGroup::kTraffic);
  EXPECT_GT(s.vehicles[0].x_m, 100.0);  // well past the end of the acceleration lane
}

TEST(Bridge, EgoThatBrakesToAStopBeforeTheGoalStalls) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  const auto sc =
      scenario::test_scenario(w.config, {25.0, 100.0, 0.0}, config::TrafficPolicy::kConstant);
  auto brake = policy::make_fixed_ego_policy("brake", w.config.scene.limits);
  auto constant =
      policy::make_traffic_policy(config::TrafficPolicy::kConstant, w.config.scene.limits);
  env::Controllers c;
  c.merge = brake.get();
  c.traffic = {constant.get(), nullptr, nullptr};
  env::EpisodeRunner runner;
  const auto st = runner.run(*w.env, sc, 3, c);
  EXPECT_EQ(st.outcome, reward::Outcome::kStall);
  EXPECT_EQ(st.steps, w.config.scene.max_steps);
  const auto& ego = *w.env->snapshot().find(0);
  EXPECT_LT(ego.x_m, 0.0);
  EXPECT_EQ(ego.speed_mps, 0.0);
  EXPECT_EQ(ego.lane, LaneGroup::kRamp);
  EXPECT_NEAR(ego.x_m, -100.0 + 25.0 * 25.0 / 10.0, 1e-6);  // v^2 / (2 |a|) = 62.5 m
}

TEST(Bridge, RefusesBadCommandsBeforeTheyReachSumo) {
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  w.bridge->begin_episode();
  // off the path: moveTo with such a position would abort the process
  EXPECT_THROW(w.bridge->insert(0, spec(Role::kTraffic, -5000.0, 25.0)), SumoError);
  EXPECT_THROW(w.bridge->insert(1, spec(Role::kEgo, 80.0, 25.0)), SumoError);
  EXPECT_THROW(w.bridge->insert(2, spec(Role::kTraffic, -50.0, -3.0)), SumoError);
  EXPECT_THROW(w.bridge->command_speed(7, 20.0), SumoError);
  w.bridge->insert(3, spec(Role::kTraffic, -50.0, 25.0));
  EXPECT_THROW(w.bridge->command_speed(3, std::nan("")), SumoError);
  EXPECT_THROW(w.bridge->command_speed(3, 41.0), SumoError);
  EXPECT_THROW(w.bridge->request_merge(3), SumoError);  // traffic vehicles do not merge
  EXPECT_THROW(w.bridge->insert(3, spec(Role::kTraffic, -80.0, 25.0)), SumoError);
  try {
    w.bridge->insert(4, spec(Role::kTraffic, -5000.0, 25.0));
  } catch (const SumoError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, ::testing::HasSubstr("vehicle 'e1.4'")) << m;
    EXPECT_THAT(m, ::testing::HasSubstr("off the traffic path")) << m;
  }
  scenario::TrafficSnapshot s;
  w.bridge->step(s);  // still alive
  ASSERT_EQ(s.vehicles.size(), 1u);
  EXPECT_EQ(s.vehicles[0].slot, 3);
}

// Runs `episodes` episodes of random policies and returns every snapshot.
std::vector<scenario::TrafficSnapshot> trajectories(uint64_t seed, int episodes) {
  auto c = testing::shipped_config("three_vehicle");
  c.seed = seed;
  c.sampling.traffic_policies = {config::TrafficPolicy::kConstant, config::TrafficPolicy::kRandom};
  testing::SumoWorld w(c);
  auto ego = policy::make_fixed_ego_policy("random", c.scene.limits);
  auto constant = policy::make_traffic_policy(config::TrafficPolicy::kConstant, c.scene.limits);
  auto random = policy::make_traffic_policy(config::TrafficPolicy::kRandom, c.scene.limits);
  struct Recorder : env::StepObserver {
    std::vector<scenario::TrafficSnapshot> all;
    void on_step(const env::MergeEnv& e, std::span<const double>) override {
      all.push_back(e.snapshot());
    }
  } rec;
  env::Controllers ctl;
  ctl.merge = ego.get();
  ctl.traffic = {constant.get(), random.get(), nullptr};
  env::EpisodeRunner runner;
  for (int i = 0; i < episodes; ++i) {
    Rng draw(derive_seed(seed, "scenario", uint64_t(i)));
    runner.run(*w.env, scenario::sample_training_scenario(c, draw),
               derive_seed(seed, "episode", uint64_t(i)), ctl, &rec);
  }
  return rec.all;
}

TEST(Bridge, SameSeedSameTrajectoriesOtherSeedOthers) {
  const auto a = trajectories(5, 20);
  const auto b = trajectories(5, 20);
  const auto c = trajectories(6, 20);
  ASSERT_GT(a.size(), 100u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

long rss_kb() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

TEST(Bridge, TenThousandResetsKeepMemoryFlat) {
#ifdef RAMPMERGE_ASAN
  // ASan keeps freed memory in its quarantine (256 MB) and adds shadow pages, so RSS grows under
  // it whatever the code does; LeakSanitizer checks leaks there instead
  GTEST_SKIP() << "RSS says nothing under AddressSanitizer";
#endif
  testing::SumoWorld w(testing::shipped_config("three_vehicle"));
  const auto sc =
      scenario::test_scenario(w.config, {15.0, 50.0, 5.0}, config::TrafficPolicy::kConstant);
  std::vector<double> a(3, 0.0);
  auto episode = [&](int i) {
    w.env->reset(sc, uint64_t(i));
    for (int k = 0; k < 3; ++k) w.env->step(a);
  };
  for (int i = 0; i < 1000; ++i) episode(i);
  const long warm = rss_kb();
  for (int i = 1000; i < 10000; ++i) episode(i);
  const long after = rss_kb();
  EXPECT_EQ(w.bridge->episodes(), 10000u);
  EXPECT_LT(after - warm, 16 * 1024) << "RSS grew from " << warm << " kB to " << after << " kB";
}

TEST(Bridge, FullSceneStreamStaysAndRegenerates) {
  testing::SumoWorld w(testing::shipped_config("full_scene"));
  const auto sc =
      scenario::test_scenario(w.config, {10.0, 100.0, 0.0}, config::TrafficPolicy::kConstant);
  w.env->reset(sc, 1);
  const int initial = w.env->num_slots();
  std::vector<double> a;
  // the ego stops (brake) so the episode runs to the step limit while the stream flows past
  while (!w.env->done()) {
    a.assign(size_t(w.env->num_slots()), 0.0);
    a[0] = -5.0;
    a[1] = -5.0;
    w.env->step(a);
  }
  EXPECT_EQ(w.env->outcome(), reward::Outcome::kStall);
  // 30 s at 25 m/s moves the stream 750 m: one new vehicle per 15 m of spacing
  EXPECT_NEAR(w.env->num_slots() - initial, 750.0 / 15.0, 2.0);
  // every vehicle is still in the scene, and the newest entered at the insertion line's spacing
  EXPECT_EQ(int(w.env->snapshot().vehicles.size()), w.env->num_slots());
  double rear = 1e9;
  for (const auto& v : w.env->snapshot().vehicles) {
    if (v.role == Role::kTraffic) rear = std::min(rear, v.x_m);
  }
  EXPECT_GE(rear, sc.stream.insert_x_m - 1e-9);
  EXPECT_LE(rear, sc.stream.insert_x_m + 15.0 + 1e-9);  // the last step does not regenerate
}

}  // namespace
}  // namespace rampmerge::sumo
