#include "scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace rampmerge::scenario {
namespace {

config::Config base(SceneKind kind) {
  config::Config c;
  c.scene.kind = kind;
  return c;
}

TEST(Scenario, ThreeVehiclePlacementFollowsDifferentialAndGap) {
  const auto s =
      test_scenario(base(SceneKind::kThreeVehicle), {15.0, 60.0, -10.0}, TrafficPolicy::kRandom);
  ASSERT_EQ(s.vehicles.size(), 3u);
  const auto& ego = s.vehicles[0];
  const auto& rear = s.vehicles[1];
  const auto& front = s.vehicles[2];
  EXPECT_EQ(ego.role, Role::kEgo);
  EXPECT_EQ(ego.x_m, -60.0);                               // L before the goal
  EXPECT_EQ(ego.x_m - rear.x_m, -10.0);                    // d = x_ego - x_R
  EXPECT_EQ(front.x_m - front.length_m - rear.x_m, 15.0);  // F's rear is `gap` ahead of R's front
  for (const auto& v : s.vehicles) {
    EXPECT_EQ(v.speed_mps, 25.0);
    EXPECT_EQ(v.length_m, 5.0);
  }
  EXPECT_EQ(rear.policy, TrafficPolicy::kRandom);
  EXPECT_EQ(front.policy, TrafficPolicy::kRandom);
  EXPECT_EQ(rear.tiv_threshold_s, 0.8);
}

TEST(Scenario, FullSceneStreamCoversBothSidesAtTheGap) {
  const auto s =
      test_scenario(base(SceneKind::kFullScene), {10.0, 50.0, 5.0}, TrafficPolicy::kConstant);
  ASSERT_GE(s.vehicles.size(), 4u);
  EXPECT_EQ(s.vehicles[1].role, Role::kFrontMerge);
  EXPECT_EQ(s.vehicles[1].x_m - s.vehicles[1].length_m - s.vehicles[0].x_m, 10.0);
  std::vector<double> xs;
  for (const auto& v : s.vehicles) {
    if (v.role == Role::kTraffic) xs.push_back(v.x_m);
  }
  ASSERT_TRUE(std::is_sorted(xs.begin(), xs.end())) << "traffic slots run upstream first";
  for (size_t i = 1; i < xs.size(); ++i) EXPECT_NEAR(xs[i] - xs[i - 1], 15.0, 1e-9);
  const double x_ref = -50.0 - 5.0;
  EXPECT_NE(std::find(xs.begin(), xs.end(), x_ref), xs.end())
      << "the reference vehicle is in the stream";
  EXPECT_LE(xs.front(), x_ref - (50.0 + 100.0));
  EXPECT_GE(xs.back(), x_ref + (50.0 + 100.0));
  EXPECT_TRUE(s.stream.regenerate);
  EXPECT_EQ(s.stream.insert_x_m, xs.front());
}

TEST(Scenario, TrafficSpanNeededCoversTheStreamOfSamplingAndTest) {
  // hand-computed: sampling L = 100, d = 10 puts the reference at -110 and the stream at spacing
  // 25 over [-110 - 150, -110 + 150] = [-260, 40]; the test cell L = 50, d = 0 puts it at -50
  // with spacing 15 over [-50 - 100, -50 + 100], the last one at -50 + 7 * 15 = 55
  config::Config c = base(SceneKind::kFullScene);
  c.scene.stream_extent_m = 50.0;
  c.sampling.ramp_length_m = {100.0, 100.0};
  c.sampling.differential_m = {10.0, 10.0};
  c.sampling.gap_m = {20.0, 20.0};
  c.sampling.traffic_length_m = {5.0, 5.0};
  c.test.ramp_lengths_m = {50.0};
  c.test.differentials_m = {0.0};
  c.test.gaps_m = {10.0};
  c.test.length_m = 5.0;
  const TrafficSpan span = traffic_span_needed(c);
  EXPECT_DOUBLE_EQ(span.lo_m, -260.0);
  EXPECT_STREQ(span.lo_from, "sampling");
  EXPECT_DOUBLE_EQ(span.hi_m, 55.0);
  EXPECT_STREQ(span.hi_from, "test");

  // the three-vehicle scene places R at the reference and F gap + length ahead
  c.scene.kind = SceneKind::kThreeVehicle;
  const TrafficSpan three = traffic_span_needed(c);
  EXPECT_DOUBLE_EQ(three.lo_m, -110.0);  // sampling's R
  EXPECT_DOUBLE_EQ(three.hi_m, -35.0);   // test's F: -50 + 10 + 5
  EXPECT_STREQ(three.hi_from, "test");
}

TEST(Scenario, FrontMergeVehicleThatDoesNotFitOnTheRampIsLeftOut) {
  const auto s =
      test_scenario(base(SceneKind::kFullScene), {100.0, 50.0, 0.0}, TrafficPolicy::kConstant);
  EXPECT_EQ(std::count_if(s.vehicles.begin(), s.vehicles.end(),
                          [](const VehicleSpec& v) { return v.role == Role::kFrontMerge; }),
            0);
}

TEST(Scenario, TrainingDrawsStayInTheirRangesAndDependOnTheSeed) {
  config::Config c = base(SceneKind::kThreeVehicle);
  Rng a(5), b(5), other(6);
  for (int i = 0; i < 200; ++i) {
    const auto s = sample_training_scenario(c, a);
    EXPECT_EQ(s, sample_training_scenario(c, b));
    EXPECT_GE(s.ramp_length_m, 10.0);
    EXPECT_LE(s.ramp_length_m, 150.0);
    EXPECT_GE(s.differential_m, -30.0);
    EXPECT_LE(s.differential_m, 30.0);
    for (const auto& v : s.vehicles) {
      EXPECT_GE(v.speed_mps, 20.0);
      EXPECT_LE(v.speed_mps, 30.0);
      if (v.role == Role::kTraffic) {
        EXPECT_GE(v.length_m, 4.5);
        EXPECT_LE(v.length_m, 5.5);
        EXPECT_GE(v.tiv_threshold_s, 0.5);
        EXPECT_LE(v.tiv_threshold_s, 2.5);
      } else {
        EXPECT_EQ(v.length_m, 5.0);
      }
    }
  }
  EXPECT_NE(sample_training_scenario(c, a), sample_training_scenario(c, other));
}

TEST(Scenario, TrainingPoliciesAreDrawnUniformly) {
  config::Config c = base(SceneKind::kTwoVehicle);
  Rng rng(11);
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 3000; ++i)
    ++counts[static_cast<int>(sample_training_scenario(c, rng).vehicles[1].policy)];
  for (int n : counts) EXPECT_NEAR(n, 1000, 120);
}

TEST(Scenario, GridIsGapMajorAndComplete) {
  const config::TestConfig t;
  const auto cells = test_grid(t);
  ASSERT_EQ(cells.size(), 6u * 12u * 9u);
  EXPECT_EQ(cells.front(), (GridCell{5, 10, -20}));
  EXPECT_EQ(cells[1], (GridCell{5, 10, -15}));
  EXPECT_EQ(cells.back(), (GridCell{100, 150, 20}));
}

}  // namespace
}  // namespace rampmerge::scenario
