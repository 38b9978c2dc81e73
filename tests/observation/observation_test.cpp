#include "observation/observation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace rampmerge::observation {
namespace {

using scenario::LaneGroup;
using scenario::Role;

VehicleState veh(int slot, Role role, LaneGroup lane, double x, double v, double len = 5.0) {
  return {slot, role, lane, x, v, len};
}

// scaled value of raw v on range r, computed independently of scale()
float expect_scaled(double v, double lo, double hi) {
  const double c = std::fmin(std::fmax(v, lo), hi);
  return static_cast<float>((c - lo) / (hi - lo) * 2.0 - 1.0);
}

TEST(Observation, ThreeVehicleMergeStateMatchesTableOne) {
  // ego at -40 m doing 24 m/s; R front at -46 (gap 1 m behind ego's rear at -45), F front at -28
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -40.0, 24.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -46.0, 27.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -28.0, 22.0, 4.5)};
  const Observation o = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0]);
  ASSERT_EQ(o.size, 6);
  EXPECT_DOUBLE_EQ(o.raw[0], 1.0);   // gap to rear: -40 - 5 - (-46)
  EXPECT_DOUBLE_EQ(o.raw[1], 3.0);   // rear closing: 27 - 24
  EXPECT_DOUBLE_EQ(o.raw[2], 7.5);   // gap to front: -28 - 4.5 - (-40)
  EXPECT_DOUBLE_EQ(o.raw[3], 2.0);   // front closing: 24 - 22
  EXPECT_DOUBLE_EQ(o.raw[4], 40.0);  // distance to goal
  EXPECT_DOUBLE_EQ(o.raw[5], 24.0);  // speed
  EXPECT_FLOAT_EQ(o.scaled[0], expect_scaled(1.0, -2.5, 30));
  EXPECT_FLOAT_EQ(o.scaled[1], expect_scaled(3.0, -10, 10));
  EXPECT_FLOAT_EQ(o.scaled[4], expect_scaled(40.0, -160, 150));
  EXPECT_FLOAT_EQ(o.scaled[5], expect_scaled(24.0, 0, 40));
  for (int i = 0; i < o.size; ++i) {
    EXPECT_GE(o.scaled[i], -1.0f);
    EXPECT_LE(o.scaled[i], 1.0f);
  }
}

TEST(Observation, ValuesAreClippedToTheirRanges) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -155.0, 39.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -200.0, 10.0),   // gap 40 m: > 30
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -152.0, 25.0)};  // overlap 2 m
  s.vehicles[2].length_m = 8.0;  // gap -155 ... front rear at -160: gap = -160 - (-155) = -5 < -2.5
  const Observation o = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0]);
  EXPECT_DOUBLE_EQ(o.raw[0], 40.0);
  EXPECT_FLOAT_EQ(o.scaled[0], 1.0f);   // clipped at 30
  EXPECT_FLOAT_EQ(o.scaled[1], -1.0f);  // closing 10 - 39 = -29, clipped at -10
  EXPECT_DOUBLE_EQ(o.raw[2], -5.0);
  EXPECT_FLOAT_EQ(o.scaled[2], -1.0f);  // clipped at -2.5
  EXPECT_FLOAT_EQ(o.scaled[3], 1.0f);   // 39 - 25 = 14, clipped at 10
  EXPECT_FLOAT_EQ(o.scaled[4], 1.0f);   // goal gap 155, clipped at 150
}

TEST(Observation, MissingVehicleReadsAsGap100AndNoClosing) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -30.0, 25.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -50.0, 25.0)};
  const Observation o = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0]);
  EXPECT_DOUBLE_EQ(o.raw[2], 100.0);  // no traffic vehicle ahead
  EXPECT_DOUBLE_EQ(o.raw[3], 0.0);
  EXPECT_FLOAT_EQ(o.scaled[2], 1.0f);
  EXPECT_FLOAT_EQ(o.scaled[3], 0.0f);
}

TEST(Observation, FullScenePlaceholderWhenFrontMergeLeadsAllTraffic) {
  // the front merge vehicle is ahead of every traffic vehicle: it sees a placeholder 100 m ahead
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -60.0, 25.0),
                veh(1, Role::kFrontMerge, LaneGroup::kRamp, -45.0, 20.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -70.0, 25.0),
                veh(3, Role::kTraffic, LaneGroup::kTraffic, -52.0, 25.0)};
  const Observation f = observe_merge(SceneKind::kFullScene, s, s.vehicles[1]);
  ASSERT_EQ(f.size, 7);
  EXPECT_DOUBLE_EQ(f.raw[0], -45.0 - 5.0 - (-52.0));  // rear traffic: slot 3
  EXPECT_DOUBLE_EQ(f.raw[1], 5.0);
  EXPECT_DOUBLE_EQ(f.raw[2], 100.0);  // placeholder
  EXPECT_DOUBLE_EQ(f.raw[3], 0.0);
  EXPECT_FLOAT_EQ(f.scaled[6], 1.0f);  // no vehicle ahead on the ramp: TIV 100/20 clipped to 2.5
  // the ego's own-lane leader is the front merge vehicle: TIV = (-45 - 5 + 60) / 25
  const Observation e = observe_merge(SceneKind::kFullScene, s, s.vehicles[0]);
  EXPECT_DOUBLE_EQ(e.raw[6], 10.0 / 25.0);
  EXPECT_FLOAT_EQ(e.scaled[6], expect_scaled(0.4, 0, 2.5));
}

TEST(Observation, TrafficStateSeesTheEgoTivAndTimeToGoal) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -30.0, 20.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -40.0, 25.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -20.0, 30.0)};
  // R is behind the ego: gap = -30 - 5 - (-40) = 5, closing 25 - 20, proximity -1
  const Observation r = observe_traffic(SceneKind::kThreeVehicle, s, s.vehicles[1]);
  ASSERT_EQ(r.size, 5);
  EXPECT_DOUBLE_EQ(r.raw[0], 5.0);
  EXPECT_DOUBLE_EQ(r.raw[1], 5.0);
  EXPECT_DOUBLE_EQ(r.raw[2], (-20.0 - 5.0 + 40.0) / 25.0);  // TIV to F
  EXPECT_DOUBLE_EQ(r.raw[3], 40.0 / 25.0);                  // time to goal
  EXPECT_DOUBLE_EQ(r.raw[4], -1.0);
  // F is ahead of the ego: gap = -20 - 5 - (-30) = 5, closing 20 - 30, proximity +1
  const Observation f = observe_traffic(SceneKind::kThreeVehicle, s, s.vehicles[2]);
  EXPECT_DOUBLE_EQ(f.raw[0], 5.0);
  EXPECT_DOUBLE_EQ(f.raw[1], -10.0);
  EXPECT_DOUBLE_EQ(f.raw[2], 100.0 / 30.0);  // nobody ahead: gap 100
  EXPECT_FLOAT_EQ(f.scaled[2], 1.0f);
  EXPECT_FLOAT_EQ(f.scaled[3], expect_scaled(20.0 / 30.0, 0, 3));
  EXPECT_FLOAT_EQ(f.scaled[4], 1.0f);
}

TEST(Observation, FullSceneTrafficSeesBothMergeVehicles) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -60.0, 25.0),
                veh(1, Role::kFrontMerge, LaneGroup::kRamp, -20.0, 25.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -40.0, 28.0)};
  const Observation o = observe_traffic(SceneKind::kFullScene, s, s.vehicles[2]);
  ASSERT_EQ(o.size, 8);
  EXPECT_DOUBLE_EQ(o.raw[0], -40.0 - 5.0 + 60.0);  // ego behind
  EXPECT_DOUBLE_EQ(o.raw[1], 25.0 - 28.0);
  EXPECT_DOUBLE_EQ(o.raw[2], -20.0 - 5.0 + 40.0);  // front merge ahead
  EXPECT_DOUBLE_EQ(o.raw[3], 28.0 - 25.0);
  EXPECT_DOUBLE_EQ(o.raw[6], 1.0);   // ahead of the ego
  EXPECT_DOUBLE_EQ(o.raw[7], -1.0);  // behind the front merge vehicle
  // once the front merge vehicle has merged it is an own-lane leader, not a next-lane vehicle
  s.vehicles[1].lane = LaneGroup::kTraffic;
  const Observation m = observe_traffic(SceneKind::kFullScene, s, s.vehicles[2]);
  EXPECT_DOUBLE_EQ(m.raw[2], 100.0);
  EXPECT_DOUBLE_EQ(m.raw[4], 15.0 / 28.0);
}

TEST(Observation, TwoVehicleMergeStateHasFourValues) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -50.0, 25.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -58.0, 27.0)};
  const Observation o = observe_merge(SceneKind::kTwoVehicle, s, s.vehicles[0]);
  ASSERT_EQ(o.size, 4);
  EXPECT_DOUBLE_EQ(o.raw[0], -8.0);  // traffic 8 m behind, front to front
  EXPECT_DOUBLE_EQ(o.raw[1], 2.0);
  EXPECT_DOUBLE_EQ(o.raw[2], 50.0);
  EXPECT_DOUBLE_EQ(o.raw[3], 25.0);
  EXPECT_EQ(merge_names(SceneKind::kTwoVehicle).size(), 4u);
  EXPECT_EQ(traffic_names(SceneKind::kFullScene).size(), 8u);
}

// The previous action in the state (observation.include_previous_action): one more input for the
// networks it names, in every scene, and the full scene's traffic state with it is the longest.
TEST(Observation, ThePreviousActionAddsOneInputToTheNetworksItNames) {
  config::Config c;
  for (const SceneKind kind :
       {SceneKind::kTwoVehicle, SceneKind::kThreeVehicle, SceneKind::kFullScene}) {
    c.scene.kind = kind;
    c.observation.include_previous_action = config::PreviousAction::kNone;
    EXPECT_EQ(merge_size(c), merge_size(kind));
    EXPECT_EQ(traffic_size(c), traffic_size(kind));
    c.observation.include_previous_action = config::PreviousAction::kMerge;
    EXPECT_EQ(merge_size(c), merge_size(kind) + 1);
    EXPECT_EQ(traffic_size(c), traffic_size(kind));
    c.observation.include_previous_action = config::PreviousAction::kTraffic;
    EXPECT_EQ(merge_size(c), merge_size(kind));
    EXPECT_EQ(traffic_size(c), traffic_size(kind) + 1);
    c.observation.include_previous_action = config::PreviousAction::kBoth;
    EXPECT_EQ(merge_size(c), merge_size(kind) + 1);
    EXPECT_EQ(traffic_size(c), traffic_size(kind) + 1);
  }
  c.scene.kind = SceneKind::kThreeVehicle;
  EXPECT_EQ(merge_size(c), 7);
  EXPECT_EQ(traffic_size(c), 6);
  c.scene.kind = SceneKind::kFullScene;
  EXPECT_EQ(traffic_size(c), kMaxSize);
}

// The appended value: the applied acceleration, clipped to the action bounds and scaled onto
// [-1, 1] as the actor's output is mapped (a_min -> -1, a_max -> +1).
TEST(Observation, ThePreviousActionIsScaledByTheActionBounds) {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -40.0, 24.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -46.0, 27.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -28.0, 22.0, 4.5)};
  const Limits lim;  // [-5, 4]
  const Observation table1 = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0]);
  for (const double a : {-5.0, -2.5, 0.0, 1.5, 4.0, 7.0}) {
    Observation o = table1;
    add_previous_action(o, a, lim);
    ASSERT_EQ(o.size, 7);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(o.scaled[size_t(i)], table1.scaled[size_t(i)]);
    EXPECT_DOUBLE_EQ(o.raw[6], a);
    EXPECT_FLOAT_EQ(o.scaled[6], expect_scaled(a, -5.0, 4.0)) << a;
  }
  Observation o = table1;
  add_previous_action(o, 0.0, lim);
  EXPECT_FLOAT_EQ(o.scaled[6], 1.0f / 9.0f);  // 0 m/s^2 on [-5, 4]
  add_previous_action(o, -5.0, lim);          // room for the longest state's one more
  EXPECT_EQ(o.scaled[7], -1.0f);
}

TEST(Observation, TivAtStandstill) {
  TrafficSnapshot s;
  s.vehicles = {veh(1, Role::kTraffic, LaneGroup::kTraffic, -40.0, 0.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -30.0, 0.0)};
  EXPECT_TRUE(std::isinf(tiv_to_leader(s, s.vehicles[0])));
  s.vehicles[1].x_m = -37.0;  // overlapping
  EXPECT_EQ(tiv_to_leader(s, s.vehicles[0]), 0.0);
}

// Sensor noise (docs/model.md §5, "Variants"; the paper's Future Work).

// The 3V ego between two traffic vehicles, every value inside its range.
TrafficSnapshot three_vehicle_snapshot() {
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -40.0, 24.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -50.0, 25.0),
                veh(2, Role::kTraffic, LaneGroup::kTraffic, -25.0, 22.0)};
  return s;
}

// Bit for bit: every raw and scaled value, and the size (not the padding).
bool same_bits(const Observation& a, const Observation& b) {
  return a.size == b.size &&
         std::memcmp(a.raw.data(), b.raw.data(), sizeof(double) * a.raw.size()) == 0 &&
         std::memcmp(a.scaled.data(), b.scaled.data(), sizeof(float) * a.scaled.size()) == 0;
}

struct Moments {
  double mean = 0.0;
  double sd = 0.0;
};
Moments moments(const std::vector<double>& x) {
  Moments m;
  for (double v : x) m.mean += v;
  m.mean /= double(x.size());
  for (double v : x) m.sd += (v - m.mean) * (v - m.mean);
  m.sd = std::sqrt(m.sd / double(x.size() - 1));
  return m;
}

TEST(SensorNoise, EachGroupHasMeanZeroAndItsStdOver10000Draws) {
  const TrafficSnapshot s = three_vehicle_snapshot();
  const config::ObservationConfig stds{0.5, 0.3, 0.2, false};
  const Observation clean_merge = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0]);
  const Observation clean_traffic = observe_traffic(SceneKind::kThreeVehicle, s, s.vehicles[1]);
  Rng rng(derive_seed(7, "observation_noise"));
  const SensorNoise noise{stds, rng};
  constexpr int kDraws = 10000;
  std::vector<double> gap, speed, time;
  for (int i = 0; i < kDraws; ++i) {
    const Observation m = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0], &noise);
    gap.push_back(m.raw[2] - clean_merge.raw[2]);    // gap to the front vehicle
    speed.push_back(m.raw[1] - clean_merge.raw[1]);  // closing speed to the rear vehicle
    const Observation t = observe_traffic(SceneKind::kThreeVehicle, s, s.vehicles[1], &noise);
    time.push_back(t.raw[2] - clean_traffic.raw[2]);  // TIV
    EXPECT_EQ(t.raw[4], clean_traffic.raw[4]);        // the proximity sign gets none
  }
  // 4 standard errors: the mean's is sd / 100, the sd's about sd / 141
  const struct {
    const char* name;
    const std::vector<double>& x;
    double sd;
  } groups[] = {{"gap", gap, 0.5}, {"speed", speed, 0.3}, {"time", time, 0.2}};
  for (const auto& g : groups) {
    const Moments m = moments(g.x);
    EXPECT_NEAR(m.mean, 0.0, 4.0 * g.sd / 100.0) << g.name;
    EXPECT_NEAR(m.sd, g.sd, 4.0 * g.sd / 141.0) << g.name;
  }
}

TEST(SensorNoise, TheSameSeedGivesTheSameNoise) {
  const TrafficSnapshot s = three_vehicle_snapshot();
  const config::ObservationConfig stds{1.0, 1.0, 1.0, false};
  auto reading = [&](uint64_t seed) {
    Rng rng(seed);
    const SensorNoise noise{stds, rng};
    return observe_merge(SceneKind::kFullScene, s, s.vehicles[0], &noise);
  };
  EXPECT_EQ(reading(11), reading(11));
  EXPECT_NE(reading(11).raw, reading(12).raw);
}

TEST(SensorNoise, ZeroNoiseIsBitIdenticalAndDrawsNothing) {
  const TrafficSnapshot s = three_vehicle_snapshot();
  const config::ObservationConfig off;
  Rng rng(5);
  const Rng untouched = rng;
  const SensorNoise noise{off, rng};
  for (SceneKind kind : {SceneKind::kTwoVehicle, SceneKind::kThreeVehicle, SceneKind::kFullScene}) {
    const Observation a = observe_merge(kind, s, s.vehicles[0]);
    const Observation b = observe_merge(kind, s, s.vehicles[0], &noise);
    EXPECT_TRUE(same_bits(a, b));
    const Observation c = observe_traffic(kind, s, s.vehicles[2]);
    const Observation d = observe_traffic(kind, s, s.vehicles[2], &noise);
    EXPECT_TRUE(same_bits(c, d));
  }
  EXPECT_EQ(rng, untouched);
  // one noisy group draws for its own variables only: speed noise leaves the gaps as they were
  const config::ObservationConfig speed_only{0.0, 1.0, 0.0, false};
  const SensorNoise some{speed_only, rng};
  const Observation a = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0]);
  const Observation b = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0], &some);
  EXPECT_EQ(b.raw[0], a.raw[0]);
  EXPECT_EQ(b.raw[2], a.raw[2]);
  EXPECT_EQ(b.raw[4], a.raw[4]);
  EXPECT_NE(b.raw[1], a.raw[1]);
  EXPECT_NE(b.raw[5], a.raw[5]);
}

TEST(SensorNoise, IsAddedBeforeTheClip) {
  // no traffic vehicle ahead: the front gap reads 100 m, far beyond the 30 m clip; noise of 1 m
  // moves the sensed value but the scaled one stays at the clip
  TrafficSnapshot s;
  s.vehicles = {veh(0, Role::kEgo, LaneGroup::kRamp, -40.0, 24.0),
                veh(1, Role::kTraffic, LaneGroup::kTraffic, -50.0, 25.0)};
  const config::ObservationConfig stds{1.0, 0.0, 0.0, false};
  Rng rng(3);
  const SensorNoise noise{stds, rng};
  for (int i = 0; i < 100; ++i) {
    const Observation o = observe_merge(SceneKind::kThreeVehicle, s, s.vehicles[0], &noise);
    EXPECT_NE(o.raw[2], kMissingGap_m);
    EXPECT_EQ(o.scaled[2], 1.0f);
    EXPECT_GE(o.scaled[0], -1.0f);
    EXPECT_LE(o.scaled[0], 1.0f);
  }
}

}  // namespace
}  // namespace rampmerge::observation
