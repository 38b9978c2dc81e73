#include "scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <vector>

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

// sampling.shared_traffic_speed: the stream drives at one drawn speed, the merge vehicles draw
// their own; off (the paper's), every traffic vehicle draws its own.
TEST(Scenario, SharedTrafficSpeedGivesTheStreamOneSpeed) {
  config::Config c = base(SceneKind::kFullScene);
  Rng rng(21);
  int distinct_streams = 0, merge_differs = 0;
  for (int i = 0; i < 100; ++i) {
    const auto s = sample_training_scenario(c, rng);
    std::vector<double> speeds;
    for (const auto& v : s.vehicles)
      if (v.role == Role::kTraffic) speeds.push_back(v.speed_mps);
    ASSERT_GT(speeds.size(), 2u);
    distinct_streams += *std::max_element(speeds.begin(), speeds.end()) >
                        *std::min_element(speeds.begin(), speeds.end());
  }
  EXPECT_EQ(distinct_streams, 100);  // the paper's: each vehicle its own speed

  c.sampling.shared_traffic_speed = true;
  std::vector<double> stream_speeds;
  for (int i = 0; i < 100; ++i) {
    const auto s = sample_training_scenario(c, rng);
    std::optional<double> stream;
    for (const auto& v : s.vehicles) {
      if (v.role != Role::kTraffic) continue;
      if (!stream) stream = v.speed_mps;
      EXPECT_EQ(v.speed_mps, *stream);
    }
    ASSERT_TRUE(stream.has_value());
    EXPECT_GE(*stream, 20.0);
    EXPECT_LE(*stream, 30.0);
    stream_speeds.push_back(*stream);
    merge_differs += s.vehicles[0].speed_mps != *stream;
  }
  EXPECT_EQ(merge_differs, 100);
  std::sort(stream_speeds.begin(), stream_speeds.end());
  EXPECT_LT(stream_speeds.front(), 22.0);  // a fresh draw per episode, over the whole range
  EXPECT_GT(stream_speeds.back(), 28.0);

  // the three-vehicle scene's R and F share it too, so their gap holds
  c.scene.kind = SceneKind::kThreeVehicle;
  const auto s = sample_training_scenario(c, rng);
  EXPECT_EQ(s.vehicles[1].speed_mps, s.vehicles[2].speed_mps);
}

TEST(Scenario, TrainingPoliciesAreDrawnUniformly) {
  config::Config c = base(SceneKind::kTwoVehicle);
  Rng rng(11);
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 3000; ++i)
    ++counts[static_cast<int>(sample_training_scenario(c, rng).vehicles[1].policy)];
  for (int n : counts) EXPECT_NEAR(n, 1000, 120);
}

// sampling.shared_policy_fraction: that share of the episodes has one policy for the whole stream
// (its regenerated vehicles too), uniform over the three; off (the paper's), each vehicle draws
// its own, so a full-scene stream of 20-odd vehicles is uniform only by chance (a short, sparse
// one).
TEST(Scenario, SharedPolicyFractionGivesThatShareOneStreamPolicy) {
  config::Config c = base(SceneKind::kFullScene);
  const auto count_shared = [&c](uint64_t seed, int n, int per_policy[3], int& by_chance) {
    Rng rng(seed);
    int shared = 0;
    by_chance = 0;
    for (int i = 0; i < n; ++i) {
      const auto s = sample_training_scenario(c, rng);
      std::vector<TrafficPolicy> seen;
      for (const auto& v : s.vehicles) {
        if (v.role == Role::kTraffic && std::find(seen.begin(), seen.end(), v.policy) == seen.end())
          seen.push_back(v.policy);
      }
      EXPECT_FALSE(seen.empty());
      if (s.stream.policies.size() == 1) {  // a shared draw: the stream regenerates with it too
        ++shared;
        EXPECT_EQ(seen, s.stream.policies);
        ++per_policy[static_cast<int>(seen.front())];
      } else {
        EXPECT_EQ(s.stream.policies, c.sampling.traffic_policies);
        by_chance += seen.size() == 1;
      }
    }
    return shared;
  };
  int none[3] = {0, 0, 0}, all[3] = {0, 0, 0}, half[3] = {0, 0, 0}, by_chance = 0;
  EXPECT_EQ(count_shared(31, 300, none, by_chance), 0);  // the paper's
  EXPECT_LT(by_chance, 10);
  c.sampling.shared_policy_fraction = 1.0;
  EXPECT_EQ(count_shared(31, 300, all, by_chance), 300);
  for (int n : all) EXPECT_NEAR(n, 100, 30);  // each policy about a third
  c.sampling.shared_policy_fraction = 0.5;
  EXPECT_NEAR(count_shared(32, 400, half, by_chance), 200, 40);
}

TEST(Scenario, GridIsGapMajorAndComplete) {
  const config::TestConfig t;
  const auto cells = test_grid(t);
  ASSERT_EQ(cells.size(), 6u * 12u * 9u);
  EXPECT_EQ(cells.front(), (GridCell{5, 10, -20}));
  EXPECT_EQ(cells[1], (GridCell{5, 10, -15}));
  EXPECT_EQ(cells.back(), (GridCell{100, 150, 20}));
}

// Issue 18 item 4: one speed (the default) is the paper's grid cell for cell; several speeds are
// the outermost axis, each a copy of it at its speed, which the scenario's vehicles start at.
TEST(Scenario, OneSpeedGridHasTheCellsOfThePaperGrid) {
  const config::TestConfig t;
  ASSERT_EQ(t.speeds_mps, (std::vector<double>{25.0}));
  std::vector<GridCell> paper;  // gap-major, then ramp length, then differential
  for (double g : t.gaps_m) {
    for (double L : t.ramp_lengths_m) {
      for (double d : t.differentials_m) paper.push_back({g, L, d, 25.0});
    }
  }
  EXPECT_EQ(test_grid(t), paper);
}

TEST(Scenario, SpeedsAreTheOutermostGridAxis) {
  config::Config c = base(SceneKind::kThreeVehicle);
  c.test.speeds_mps = {20.0, 30.0};
  const auto cells = test_grid(c.test);
  const size_t per_speed = 6u * 12u * 9u;
  ASSERT_EQ(cells.size(), 2 * per_speed);
  config::TestConfig one = c.test;
  one.speeds_mps = {25.0};
  const auto paper = test_grid(one);
  for (size_t i = 0; i < cells.size(); ++i) {
    const GridCell& p = paper[i % per_speed];
    EXPECT_EQ(cells[i],
              (GridCell{p.gap_m, p.ramp_length_m, p.differential_m, i < per_speed ? 20.0 : 30.0}))
        << i;
  }
  for (const auto& v : test_scenario(c, cells.back(), TrafficPolicy::kConstant).vehicles) {
    EXPECT_EQ(v.speed_mps, 30.0);
  }
}

// Issue 18 item 5: in a mix, R drives the first name, the vehicle ahead the second, and so on.
TEST(Scenario, MixedTrafficTakesTheNamesInTurnFromTheReferenceVehicle) {
  const auto mix = config::parse_mix("constant+random");
  ASSERT_TRUE(mix);
  const auto s = test_scenario(base(SceneKind::kThreeVehicle), {15.0, 60.0, -10.0}, *mix);
  ASSERT_EQ(s.vehicles.size(), 3u);
  EXPECT_EQ(s.vehicles[1].policy, TrafficPolicy::kConstant);  // R
  EXPECT_EQ(s.vehicles[2].policy, TrafficPolicy::kRandom);    // F
  // the geometry is the one-policy scenario's
  const auto one =
      test_scenario(base(SceneKind::kThreeVehicle), {15.0, 60.0, -10.0}, TrafficPolicy::kConstant);
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(s.vehicles[i].x_m, one.vehicles[i].x_m);

  // the full scene: downstream of R the names repeat, upstream they count backwards, and the
  // stream draws later vehicles from the mix's names
  const auto three = config::parse_mix("reactive+constant+random");
  ASSERT_TRUE(three);
  const auto fs = test_scenario(base(SceneKind::kFullScene), {10.0, 50.0, 5.0}, *three);
  const double x_ref = -50.0 - 5.0;
  size_t ref = 0;
  for (size_t i = 0; i < fs.vehicles.size(); ++i) {
    if (fs.vehicles[i].role == Role::kTraffic && fs.vehicles[i].x_m == x_ref) ref = i;
  }
  ASSERT_GT(ref, 0u);
  for (size_t i = 0; i < fs.vehicles.size(); ++i) {
    if (fs.vehicles[i].role != Role::kTraffic) continue;
    const int64_t k = int64_t(i) - int64_t(ref);
    EXPECT_EQ(fs.vehicles[i].policy, three->at(k)) << "vehicle " << k << " ahead of R";
  }
  EXPECT_EQ(fs.vehicles[ref - 1].policy, TrafficPolicy::kRandom);  // R's follower: the last name
  EXPECT_EQ(fs.stream.policies, three->policies);
}

}  // namespace
}  // namespace rampmerge::scenario
