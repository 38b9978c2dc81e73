#include "config/config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>

#include "config/schema.hpp"
#include "core/error.hpp"

namespace rampmerge::config {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = RAMPMERGE_SOURCE_DIR;
const fs::path kConfigs = kSource / "configs";

// Parses `text` as a config in configs/ (so "../sumo_networks/taper" resolves) and returns the
// ConfigError message, or "" if it parsed.
std::string error_of(const std::string& text) {
  try {
    (void)parse_config(text, "bad.toml", kConfigs);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

constexpr const char* kHeader = "[scene]\nnetwork = \"../sumo_networks/taper\"\n";

TEST(Config, ShippedConfigsLoadWithTheirScenes) {
  EXPECT_EQ(load_config(kConfigs / "two_vehicle.toml").scene.kind, SceneKind::kTwoVehicle);
  EXPECT_EQ(load_config(kConfigs / "three_vehicle.toml").scene.kind, SceneKind::kThreeVehicle);
  EXPECT_EQ(load_config(kConfigs / "full_scene.toml").scene.kind, SceneKind::kFullScene);
  // and every other file there and below (paper/, variants/) loads too (a shipped config with a
  // stale key fails here)
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(kConfigs)) {
    if (e.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(load_config(e.path())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 19);
}

// The defaults are the SPEC's values, but for the departures (tests/config/paper_config_test.cpp).
TEST(Config, DefaultsAreTheSpecValues) {
  const Config c = parse_config(kHeader, "x.toml", kConfigs);
  EXPECT_EQ(c.scene.limits.dt_s, 0.1);
  EXPECT_EQ(c.scene.limits.a_min_mps2, -5.0);
  EXPECT_EQ(c.scene.limits.a_max_mps2, 4.0);
  EXPECT_EQ(c.scene.limits.v_max_mps, 40.0);
  EXPECT_EQ(c.scene.max_steps, 300);
  EXPECT_EQ(c.scene.collision_tolerance_m, 1e-6);
  EXPECT_EQ(c.sampling.ramp_length_m, (Range{10, 150}));
  EXPECT_EQ(c.sampling.differential_m, (Range{-30, 30}));
  EXPECT_EQ(c.sampling.gap_m, (Range{5, 100}));
  EXPECT_EQ(c.sampling.tiv_threshold_s, (Range{0.5, 2.5}));
  EXPECT_EQ(c.test.ramp_lengths_m.size(), 12u);
  EXPECT_EQ(c.test.differentials_m.size(), 9u);
  EXPECT_EQ(c.test.gaps_m.size(), 6u);
  EXPECT_EQ(c.test.tiv_threshold_s, 0.8);
  EXPECT_EQ(c.test.random_episodes, 20);
  EXPECT_EQ(c.reward.collision_at_fault, -1e5);
  EXPECT_EQ(c.reward.collision_not_at_fault, -1e6);
  EXPECT_EQ(c.learner.hidden, (std::vector<int>{30, 30}));
  EXPECT_EQ(c.learner.gamma, 0.9);
  EXPECT_EQ(c.learner.replay_capacity, 200000);  // [default; paper: 10,000]
  EXPECT_EQ(c.learner.batch_size, 32);
  EXPECT_EQ(c.learner.sigma_decay, 0.999995);
  EXPECT_EQ(c.learner.n_step, 3);             // [default; paper: 1]
  EXPECT_EQ(c.train.checkpoint_every, 5000);  // [default; paper: 25,000]
  EXPECT_EQ(c.train.eval_random_episodes,
            c.test.random_episodes);  // each checkpoint: the full test
}

TEST(Config, ResolvedTomlReadsBackToTheSameConfig) {
  Config c = load_config(kConfigs / "full_scene.toml");
  c.seed = 77;
  c.sampling.gap_m = {6.5, 7.25};
  c.learner.hidden = {16, 8, 4};
  const Config back = parse_config(to_toml(c), "resolved.toml", kConfigs);
  EXPECT_EQ(back, c);
  EXPECT_EQ(config_hash(back), config_hash(c));
  c.seed = 78;
  EXPECT_NE(config_hash(back), config_hash(c));
}

TEST(Config, DeparturesListOnlyTheKeysThatDifferFromTheirDefaults) {
  EXPECT_EQ(departures_toml(Config{}), "");
  Config c;
  c.learner.n_step = 1;
  c.test.gaps_m = {5.0, 15.0};
  c.seed = c.seed + 1;
  EXPECT_EQ(departures_toml(c), "seed = " + std::to_string(c.seed) +
                                    "\n[test]\ngaps_m = [5.0, 15.0]  # m\n"
                                    "[learner]\nn_step = 1  # steps\n");
  // the hash follows the departures: equal configs agree, a changed key disagrees
  EXPECT_NE(departures_hash(Config{}), departures_hash(c));
  Config a = load_config(kConfigs / "three_vehicle.toml");
  const Config back = parse_config(to_toml(a), "resolved.toml", kConfigs);
  EXPECT_EQ(departures_hash(back), departures_hash(a));
  a.learner.n_step = 2;
  EXPECT_NE(departures_hash(back), departures_hash(a));
}

TEST(Config, UnknownKeyNamesFileKeyAndValue) {
  const std::string e = error_of(std::string(kHeader) + "dt = 0.2\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml:3")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("unknown key 'scene.dt'")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("0.2")) << e;
  EXPECT_THAT(error_of(std::string(kHeader) + "[trainer]\nepisodes = 3\n"),
              ::testing::HasSubstr("unknown key 'trainer'"));
  EXPECT_THAT(error_of(std::string("sed = 3\n") + kHeader),
              ::testing::HasSubstr("unknown key 'sed'"));
}

// rampmerge sweep --set: one key of a loaded config, checked as the file's key would be.
TEST(Config, WithOverrideSetsOneKeyAndRefusesBadOnes) {
  const Config base = load_config(kConfigs / "three_vehicle.toml");
  const Config td3 = with_override(base, "learner.algorithm=td3", "--set");
  EXPECT_EQ(td3.learner.algorithm, Algorithm::kTd3);
  EXPECT_EQ(with_override(base, "learner.algorithm=\"td3\"", "--set"), td3);
  Config expect = base;
  expect.learner.algorithm = Algorithm::kTd3;
  EXPECT_EQ(td3, expect);  // nothing else moved
  EXPECT_EQ(with_override(base, "learner.hidden=[64, 64]", "--set").learner.hidden,
            (std::vector<int>{64, 64}));
  EXPECT_EQ(with_override(base, "learner.gamma=0.95", "--set").learner.gamma, 0.95);
  auto refusal = [&](const std::string& a) {
    try {
      (void)with_override(base, a, "--set");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(refusal("seed=7"), ::testing::HasSubstr("expected table.key=value"));
  EXPECT_THAT(refusal("learner.gama=0.9"), ::testing::HasSubstr("unknown key 'learner.gama'"));
  EXPECT_THAT(refusal("lerner.gamma=0.9"), ::testing::HasSubstr("unknown table 'lerner'"));
  EXPECT_THAT(refusal("learner.gamma=7"), ::testing::HasSubstr("learner.gamma"));
  EXPECT_THAT(refusal("sampling.shared_policy_fraction=1.5"),
              ::testing::HasSubstr("sampling.shared_policy_fraction"));
  EXPECT_THAT(refusal("learner.algorithm=sac"), ::testing::HasSubstr("sac"));
}

TEST(Config, WrongTypeNamesKeyAndValue) {
  const std::string e = error_of(std::string(kHeader) + "max_steps = \"many\"\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'scene.max_steps'")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("many")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("integer")) << e;
  EXPECT_THAT(error_of(std::string(kHeader) + "[learner]\nhidden = [30, 2.5]\n"),
              ::testing::HasSubstr("learner.hidden"));
  EXPECT_THAT(error_of(std::string(kHeader) + "kind = \"four_vehicle\"\n"),
              ::testing::HasSubstr("must be one of"));
}

TEST(Config, OutOfRangeNamesKeyValueAndBounds) {
  const std::string e = error_of(std::string(kHeader) + "dt_s = -0.1\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'scene.dt_s' = -0.1")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("must be in [0.01, 1.0]")) << e;
  EXPECT_THAT(error_of(std::string(kHeader) + "[sampling]\ngap_m = [50, 5]\n"),
              ::testing::HasSubstr("lo <= hi"));
  EXPECT_THAT(error_of(std::string(kHeader) + "[learner]\ngamma = 1.5\n"),
              ::testing::HasSubstr("learner.gamma"));
  EXPECT_THAT(
      error_of(std::string(kHeader) + "[test]\ntraffic_policies = [\"constant\", \"lazy\"]\n"),
      ::testing::HasSubstr("test.traffic_policies"));
  EXPECT_THAT(error_of(std::string(kHeader) + "[test]\nspeed_mps = 45\n"),
              ::testing::HasSubstr("v_max"));
}

// The paper's Future Work as options (issue 18): sensor noise and an under-powered ego, off by
// default, and bad values refused naming the file, the key and the value.
TEST(Config, SensorNoiseAndEgoLimitsAreOffByDefault) {
  const Config c = parse_config(kHeader, "x.toml", kConfigs);
  EXPECT_EQ(c.observation, ObservationConfig{});
  EXPECT_FALSE(c.observation.noisy());
  EXPECT_FALSE(c.observation.noise_in_test);
  EXPECT_FALSE(c.test.ego_limited());
  const Config set = parse_config(std::string(kHeader) +
                                      "[test]\nego_limits_mps2 = [-3, 2]\n"
                                      "[observation]\nnoise_gap_m = 0.5\nnoise_speed_mps = 0.25\n"
                                      "noise_time_s = 0.1\nnoise_in_test = true\n",
                                  "x.toml", kConfigs);
  EXPECT_EQ(set.test.ego_limits_mps2, (Range{-3, 2}));
  EXPECT_TRUE(set.test.ego_limited());
  EXPECT_EQ(set.observation, (ObservationConfig{0.5, 0.25, 0.1, true}));
  EXPECT_EQ(parse_config(to_toml(set), "resolved.toml", kConfigs), set);
  EXPECT_NE(config_hash(set), config_hash(c));
}

// Issue 18 items 4 and 5: a speed axis and mixed traffic in test, off by default; the earlier key
// test.speed_mps still reads, as a one-speed axis; bad values are refused naming file and key.
TEST(Config, SpeedsAndMixesAreOffByDefaultAndTheOldSpeedKeyStillReads) {
  const Config c = parse_config(kHeader, "x.toml", kConfigs);
  EXPECT_EQ(c.test.speeds_mps, (std::vector<double>{25.0}));
  EXPECT_TRUE(c.test.traffic_mixes.empty());
  const Config old =
      parse_config(std::string(kHeader) + "[test]\nspeed_mps = 20\n", "x.toml", kConfigs);
  EXPECT_EQ(old.test.speeds_mps, (std::vector<double>{20.0}));
  // the resolved config writes the list only, and reads back the same
  EXPECT_EQ(to_toml(old).find("speed_mps = 20"), std::string::npos);
  EXPECT_NE(to_toml(old).find("speeds_mps = [20.0]"), std::string::npos);
  EXPECT_EQ(parse_config(to_toml(old), "resolved.toml", kConfigs), old);
  // an override of the old key replaces the list
  EXPECT_EQ(with_override(c, "test.speed_mps=15", "--set").test.speeds_mps,
            (std::vector<double>{15.0}));

  const Config set = parse_config(std::string(kHeader) +
                                      "[test]\nspeeds_mps = [15, 20, 30]\n"
                                      "traffic_mixes = [\"constant+random\", "
                                      "\"reactive+constant+constant\"]\n",
                                  "x.toml", kConfigs);
  EXPECT_EQ(set.test.speeds_mps, (std::vector<double>{15.0, 20.0, 30.0}));
  ASSERT_EQ(set.test.traffic_mixes.size(), 2u);
  EXPECT_EQ(set.test.traffic_mixes[0].name(), "constant+random");
  EXPECT_EQ(set.test.traffic_mixes[1].policies,
            (std::vector<TrafficPolicy>{TrafficPolicy::kReactive, TrafficPolicy::kConstant,
                                        TrafficPolicy::kConstant}));
  EXPECT_EQ(parse_config(to_toml(set), "resolved.toml", kConfigs), set);
  EXPECT_NE(config_hash(set), config_hash(c));
}

// train.demo_fraction: off by default; its teacher's world holds constant and random traffic
// only, so a sampling with neither is refused naming the key; out of [0, 1] is refused too.
TEST(Config, DemoFractionIsOffByDefaultAndNeedsTrafficTheTeacherKnows) {
  EXPECT_EQ(parse_config(kHeader, "x.toml", kConfigs).train.demo_fraction, 0.0);
  const Config set =
      parse_config(std::string(kHeader) + "[train]\ndemo_fraction = 0.25\n", "x.toml", kConfigs);
  EXPECT_EQ(set.train.demo_fraction, 0.25);
  EXPECT_EQ(demo_traffic_policies(set),
            (std::vector<TrafficPolicy>{TrafficPolicy::kConstant, TrafficPolicy::kRandom}));
  std::string e = error_of(std::string(kHeader) +
                           "[sampling]\ntraffic_policies = [\"reactive\"]\n"
                           "[train]\ndemo_fraction = 0.25\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("'train.demo_fraction' = 0.25")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("lists neither")) << e;
  // the same sampling without demonstrations is fine
  EXPECT_EQ(parse_config(std::string(kHeader) + "[sampling]\ntraffic_policies = [\"reactive\"]\n",
                         "x.toml", kConfigs)
                .sampling.traffic_policies,
            (std::vector<TrafficPolicy>{TrafficPolicy::kReactive}));
  // nor can it drive an ego whose limits training draws
  e = error_of(std::string(kHeader) +
               "[sampling]\nego_a_min_mps2 = [-4.0, -3.0]\n[train]\ndemo_fraction = 0.25\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'train.demo_fraction' = 0.25")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("sampling.ego_a_min_mps2")) << e;
  e = error_of(std::string(kHeader) + "[train]\ndemo_fraction = 1.5\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'train.demo_fraction' = 1.5")) << e;
}

TEST(Config, BehaviourCloningIsOffByDefaultAndNeedsTheTeachersEpisodes) {
  EXPECT_EQ(parse_config(kHeader, "x.toml", kConfigs).learner.bc_weight, 0.0);
  const Config set = parse_config(
      std::string(kHeader) + "[learner]\nbc_weight = 2.5\n[train]\ndemo_fraction = 0.2\n", "x.toml",
      kConfigs);
  EXPECT_EQ(set.learner.bc_weight, 2.5);
  std::string e = error_of(std::string(kHeader) + "[learner]\nbc_weight = 2.5\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("'learner.bc_weight' = 2.5")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("train.demo_fraction = 0")) << e;
  EXPECT_EQ(set.learner.bc_filter, BcFilter::kQ);
  EXPECT_EQ(parse_config(std::string(kHeader) +
                             "[learner]\nbc_weight = 1.0\nbc_filter = \"return\"\n[train]\n"
                             "demo_fraction = 0.2\n",
                         "x.toml", kConfigs)
                .learner.bc_filter,
            BcFilter::kReturn);
  e = error_of(std::string(kHeader) + "[learner]\nbc_filter = \"maybe\"\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'learner.bc_filter' = 'maybe'")) << e;
  e = error_of(std::string(kHeader) + "[learner]\nbc_weight = -1\n[train]\ndemo_fraction = 0.2\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'learner.bc_weight' = -1")) << e;
}

TEST(Config, BadSpeedsAreRefused) {
  std::string e = error_of(std::string(kHeader) + "[test]\nspeeds_mps = [20, -5]\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml:4")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("'test.speeds_mps' = -5")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("must be in [0.0, 100.0]")) << e;
  e = error_of(std::string(kHeader) + "[test]\nspeed_mps = -1\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'test.speed_mps' = -1")) << e;
  e = error_of(std::string(kHeader) + "[test]\nspeeds_mps = [20, 45]\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'test.speeds_mps' = [20.0, 45.0]")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("v_max")) << e;
  EXPECT_THAT(error_of(std::string(kHeader) + "[test]\nspeeds_mps = [20, 20]\n"),
              ::testing::HasSubstr("twice"));
  EXPECT_THAT(error_of(std::string(kHeader) + "[test]\nspeeds_mps = []\n"),
              ::testing::HasSubstr("non-empty"));
  e = error_of(std::string(kHeader) + "[test]\nspeeds_mps = [20]\nspeed_mps = 25\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'test.speed_mps' = 25")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("give only one")) << e;
}

TEST(Config, BadMixesAreRefused) {
  const std::string e =
      error_of(std::string(kHeader) + "[test]\ntraffic_mixes = [\"constant+lazy\"]\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml:4")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("'test.traffic_mixes' = 'constant+lazy'")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("joined by '+'")) << e;
  for (const char* bad : {"\"constant+\"", "\"+random\"", "\"constant++random\"", "\"\"",
                          "\"constant random\"", "3"}) {
    EXPECT_THAT(error_of(std::string(kHeader) + "[test]\ntraffic_mixes = [" + bad + "]\n"),
                ::testing::HasSubstr("'test.traffic_mixes'"))
        << bad;
  }
  EXPECT_THAT(error_of(std::string(kHeader) + "[test]\ntraffic_mixes = [\"random+random\"]\n"),
              ::testing::HasSubstr("names one policy"));
  EXPECT_THAT(error_of(std::string(kHeader) +
                       "[test]\ntraffic_mixes = [\"constant+random\", \"constant+random\"]\n"),
              ::testing::HasSubstr("twice"));
  EXPECT_THAT(error_of(std::string(kHeader) +
                       "kind = \"two_vehicle\"\n[test]\ntraffic_mixes = [\"constant+random\"]\n"),
              ::testing::HasSubstr("one traffic vehicle"));
}

TEST(Config, NegativeNoiseIsRefused) {
  const std::string e = error_of(std::string(kHeader) + "[observation]\nnoise_gap_m = -0.5\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml:4")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("'observation.noise_gap_m' = -0.5")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("must be in [0.0, 100.0]")) << e;
  EXPECT_THAT(error_of(std::string(kHeader) + "[observation]\nnoise_speed_mps = -1\n"),
              ::testing::HasSubstr("'observation.noise_speed_mps' = -1"));
  EXPECT_THAT(error_of(std::string(kHeader) + "[observation]\nnoise_time_s = -0.1\n"),
              ::testing::HasSubstr("'observation.noise_time_s' = -0.1"));
  EXPECT_THAT(error_of(std::string(kHeader) + "[observation]\nnoise_in_test = 1\n"),
              ::testing::HasSubstr("must be true or false"));
}

TEST(Config, EgoLimitsOutsideTrainingsAreRefused) {
  const std::string e = error_of(std::string(kHeader) + "[test]\nego_limits_mps2 = [-6, 2]\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("'test.ego_limits_mps2' = [-6.0, 2.0]")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("within training's")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("[-5.0, 4.0]")) << e;
  EXPECT_THAT(error_of(std::string(kHeader) + "[test]\nego_limits_mps2 = [-3, 4.5]\n"),
              ::testing::HasSubstr("within training's"));
  // narrower training limits narrow what the test may ask for
  EXPECT_THAT(
      error_of(std::string(kHeader) + "a_max_mps2 = 2.0\n[test]\nego_limits_mps2 = [-3, 3]\n"),
      ::testing::HasSubstr("[-5.0, 2.0]"));
  EXPECT_THAT(error_of(std::string(kHeader) + "[test]\nego_limits_mps2 = [1, 1]\n"),
              ::testing::HasSubstr("must have lo < hi"));
  EXPECT_EQ(error_of(std::string(kHeader) + "[test]\nego_limits_mps2 = [-5, 4]\n"), "");
}

// The previous action in the state (observation.include_previous_action): off by default, one of
// four words, and round-trips through the resolved config.
TEST(Config, PreviousActionIsOffByDefaultAndNamesItsNetworks) {
  const Config c = parse_config(kHeader, "x.toml", kConfigs);
  EXPECT_EQ(c.observation.include_previous_action, PreviousAction::kNone);
  EXPECT_FALSE(c.observation.previous_action(true));
  EXPECT_FALSE(c.observation.previous_action(false));
  for (const auto& [word, merge, traffic] :
       {std::tuple{"merge", true, false}, std::tuple{"traffic", false, true},
        std::tuple{"both", true, true}}) {
    const Config set = parse_config(
        std::string(kHeader) + "[observation]\ninclude_previous_action = \"" + word + "\"\n",
        "x.toml", kConfigs);
    EXPECT_EQ(set.observation.previous_action(true), merge) << word;
    EXPECT_EQ(set.observation.previous_action(false), traffic) << word;
    EXPECT_EQ(parse_config(to_toml(set), "resolved.toml", kConfigs), set) << word;
    EXPECT_NE(config_hash(set), config_hash(c)) << word;
  }
  const std::string e =
      error_of(std::string(kHeader) + "[observation]\ninclude_previous_action = \"ego\"\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml:4")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("'observation.include_previous_action'")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("none, merge, traffic, both")) << e;
  EXPECT_THAT(error_of(std::string(kHeader) + "[observation]\ninclude_previous_action = true\n"),
              ::testing::HasSubstr("must be one of"));
}

// Domain randomization of the ego's limits (sampling.ego_a_min_mps2 / ego_a_max_mps2): off by
// default; limits outside the scene's, empty ranges and draws that could give a_min >= a_max are
// refused naming the file and the key.
TEST(Config, DrawnEgoLimitsAreOffByDefaultAndBadOnesAreRefused) {
  const Config c = parse_config(kHeader, "x.toml", kConfigs);
  EXPECT_FALSE(c.sampling.ego_limits_drawn());
  const Config set = parse_config(std::string(kHeader) +
                                      "[sampling]\nego_a_min_mps2 = [-5, -3]\n"
                                      "ego_a_max_mps2 = [2, 4]\n",
                                  "x.toml", kConfigs);
  EXPECT_TRUE(set.sampling.ego_limits_drawn());
  EXPECT_EQ(set.sampling.ego_a_min_mps2, (Range{-5, -3}));
  EXPECT_EQ(set.sampling.ego_a_max_mps2, (Range{2, 4}));
  EXPECT_EQ(parse_config(to_toml(set), "resolved.toml", kConfigs), set);
  EXPECT_NE(config_hash(set), config_hash(c));
  // one limit alone may be drawn; the other stays the scene's
  EXPECT_EQ(error_of(std::string(kHeader) + "[sampling]\nego_a_max_mps2 = [1, 4]\n"), "");

  // outside the scene's limits
  std::string e = error_of(std::string(kHeader) + "[sampling]\nego_a_min_mps2 = [-6, -3]\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml: key 'sampling.ego_a_min_mps2' = [-6.0, -3.0]"))
      << e;
  EXPECT_THAT(e, ::testing::HasSubstr("within the scene's")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("[-5.0, 4.0]")) << e;
  e = error_of(std::string(kHeader) + "a_max_mps2 = 3.0\n[sampling]\nego_a_max_mps2 = [2, 4]\n");
  EXPECT_THAT(e, ::testing::HasSubstr("'sampling.ego_a_max_mps2' = [2.0, 4.0]")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("[-5.0, 3.0]")) << e;
  // an empty range
  e = error_of(std::string(kHeader) + "[sampling]\nego_a_max_mps2 = [4, 2]\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml:4")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("'sampling.ego_a_max_mps2'")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("must have lo <= hi")) << e;
  // ranges that overlap: a draw could have a_min >= a_max
  e = error_of(std::string(kHeader) +
               "[sampling]\nego_a_min_mps2 = [-3, 1]\nego_a_max_mps2 = [0.5, 2]\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml: key 'sampling.ego_a_min_mps2' = [-3.0, 1.0] and "
                                      "key 'sampling.ego_a_max_mps2' = [0.5, 2.0]"))
      << e;
  EXPECT_THAT(e, ::testing::HasSubstr("a_min < a_max")) << e;
  e = error_of(std::string(kHeader) + "[sampling]\nego_a_max_mps2 = [-5, 2]\n");
  EXPECT_THAT(e, ::testing::HasSubstr("scene.a_min_mps2 = -5.0 and key 'sampling.ego_a_max_mps2'"))
      << e;
}

// SUMO-driven traffic (issue 18 item 6): off by default (no policy list names `sumo`), Krauss
// unless traffic.sumo_car_follow_model says IDM, and an unknown model refused naming file and key.
TEST(Config, SumoTrafficIsOffByDefaultAndItsModelIsChecked) {
  const Config c = parse_config(kHeader, "x.toml", kConfigs);
  EXPECT_FALSE(uses_sumo_traffic(c));
  EXPECT_EQ(c.traffic.sumo_car_follow_model, CarFollowModel::kKrauss);
  const Config set = parse_config(std::string(kHeader) +
                                      "[sampling]\ntraffic_policies = [\"sumo\", \"constant\"]\n"
                                      "[test]\ntraffic_policies = [\"constant\", \"sumo\"]\n"
                                      "[traffic]\nsumo_car_follow_model = \"IDM\"\n",
                                  "x.toml", kConfigs);
  EXPECT_TRUE(uses_sumo_traffic(set));
  EXPECT_EQ(set.sampling.traffic_policies,
            (std::vector<TrafficPolicy>{TrafficPolicy::kSumo, TrafficPolicy::kConstant}));
  EXPECT_EQ(set.test.traffic_policies.back(), TrafficPolicy::kSumo);
  EXPECT_EQ(set.traffic.sumo_car_follow_model, CarFollowModel::kIdm);
  EXPECT_EQ(parse_config(to_toml(set), "resolved.toml", kConfigs), set);
  // only the test's list is enough
  EXPECT_TRUE(uses_sumo_traffic(parse_config(
      std::string(kHeader) + "[test]\ntraffic_policies = [\"sumo\"]\n", "x.toml", kConfigs)));

  const std::string e =
      error_of(std::string(kHeader) + "[traffic]\nsumo_car_follow_model = \"Wiedemann\"\n");
  EXPECT_THAT(e, ::testing::HasSubstr("bad.toml:4")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("'traffic.sumo_car_follow_model' = 'Wiedemann'")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("Krauss, IDM")) << e;
  EXPECT_THAT(error_of(std::string(kHeader) + "[traffic]\nsumo_car_follow_model = \"idm\"\n"),
              ::testing::HasSubstr("must be one of Krauss, IDM"));
  EXPECT_THAT(error_of(std::string(kHeader) + "[test]\ntraffic_policies = [\"sumo2\"]\n"),
              ::testing::HasSubstr("constant, random, reactive, sumo"));
  // a test mix with sumo traffic: no bound covers it
  const std::string mix =
      error_of(std::string(kHeader) + "[test]\ntraffic_mixes = [\"constant+sumo\"]\n");
  EXPECT_THAT(mix, ::testing::HasSubstr("'test.traffic_mixes'")) << mix;
  EXPECT_THAT(mix, ::testing::HasSubstr("sumo traffic, which does not mix")) << mix;
}

TEST(Config, MissingOrAbsentNetworkIsReported) {
  EXPECT_THAT(error_of("seed = 1\n"), ::testing::HasSubstr("'scene.network' is missing"));
  const std::string e = error_of("[scene]\nnetwork = \"../sumo_networks/nowhere\"\n");
  EXPECT_THAT(e, ::testing::HasSubstr("no such folder")) << e;
  EXPECT_THAT(e, ::testing::HasSubstr("nowhere")) << e;
}

TEST(Config, BrokenTomlAndMissingFileAreReported) {
  EXPECT_THAT(error_of("[scene\n"), ::testing::HasSubstr("not valid TOML"));
  EXPECT_THROW(load_config(kConfigs / "does_not_exist.toml"), ConfigError);
}

TEST(Config, SchemaDocumentsEveryKeyWithItsOrigin) {
  const auto keys = schema();
  ASSERT_GT(keys.size(), 40u);
  for (const auto& k : keys) {
    EXPECT_FALSE(k.description.empty()) << k.key;
    EXPECT_FALSE(k.default_value.empty()) << k.key;
  }
  const std::string md = schema_markdown();
  EXPECT_THAT(md, ::testing::HasSubstr("| `scene.dt_s` | `0.1` | s | [0.01, 1.0] | [paper] |"))
      << md;
  EXPECT_THAT(md, ::testing::HasSubstr("| `scene.v_max_mps` | `40.0` | m/s |"));
}

TEST(Config, DocumentedKeyTableIsTheGeneratedOne) {
  std::ifstream in(kSource / "docs" / "config.md");
  ASSERT_TRUE(in) << "docs/config.md is missing";
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& k : schema()) {
    EXPECT_THAT(readme, ::testing::HasSubstr("`" + k.key + "`"))
        << "docs/config.md does not document " << k.key;
  }
  const std::string begin = "<!-- keys:begin -->\n", end = "<!-- keys:end -->";
  const auto b = readme.find(begin), e = readme.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  auto trim = [](std::string s) {
    while (!s.empty() && s.front() == '\n') s.erase(s.begin());
    while (!s.empty() && s.back() == '\n') s.pop_back();
    return s;
  };
  EXPECT_EQ(trim(readme.substr(b + begin.size(), e - b - begin.size())), trim(schema_markdown()))
      << "docs/config.md's key table is stale: run tools/readme_keys.sh";
}

}  // namespace
}  // namespace rampmerge::config
