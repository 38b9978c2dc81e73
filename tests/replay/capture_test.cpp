// The capture format on its own: round trip, integrity checks, names and keep rules. No SUMO.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/error.hpp"
#include "replay/capture.hpp"
#include "replay/capture_observer.hpp"
#include "replay/video.hpp"

namespace rampmerge::replay {
namespace {

namespace fs = std::filesystem;
using scenario::LaneGroup;
using scenario::Role;

// A small capture with every kind of record, and awkward numbers.
Capture sample_capture() {
  Capture c;
  c.name = "gap5_L30_d-10_random_07";
  c.source = "test";
  c.rampmerge_version = "0.1.0 (abc)";
  c.sumo_version = "SUMO v1_15_0";
  c.network = {"taper",
               "/x/sumo_networks/taper",
               "taper.net.xml",
               "0123456789abcdef",
               {"ramp_0", "acc_0"},
               {"hw_in_0", "acc_1", "hw_out_0"},
               "acc_0",
               200.0,
               "acc_1",
               {"bg.rou.xml"},
               {"00000000000000ff"}};
  c.sumo_start_time_s = 1234.5;
  c.config_hash = "feedfacecafebeef";
  c.config_toml = "# rampmerge resolved config\nseed = 1\n[scene]\nkind = \"full_scene\"\n";
  c.run_seed = 1;
  c.episode_seed = 0xfedcba9876543210ULL;  // needs all 64 bits
  c.sumo_seed = 12345;
  c.scenario.kind = config::SceneKind::kFullScene;
  c.scenario.ramp_length_m = 30.0;
  c.scenario.differential_m = -10.0;
  c.scenario.gap_m = 5.0;
  scenario::VehicleSpec ego{
      Role::kEgo, LaneGroup::kRamp, -30.0, 25.0, 5.0, config::TrafficPolicy::kConstant, 0.8};
  scenario::VehicleSpec tr{Role::kTraffic,
                           LaneGroup::kTraffic,
                           -20.0,
                           24.123456789012345,
                           4.7,
                           config::TrafficPolicy::kRandom,
                           1.2345678901234567};
  c.scenario.vehicles = {ego, tr};
  c.scenario.stream = {
      true,       5.0,        -200.0,
      {4.5, 5.5}, {0.5, 2.5}, {config::TrafficPolicy::kConstant, config::TrafficPolicy::kRandom}};
  StepRecord s0;
  s0.step = 0;
  s0.vehicles = {{0, -30.0, LaneGroup::kRamp, 25.0, "ramp_0", 70.0},
                 {1, -20.0, LaneGroup::kTraffic, 24.1, "hw_in_0", 580.0}};
  StepRecord s1;
  s1.step = 1;
  s1.actions = {{0, std::nan(""), 0.0}, {1, 0.1 + 0.2, 0.1 + 0.2}};
  s1.vehicles = {{0, -27.5 + 1e-13, LaneGroup::kRamp, 25.0, "ramp_0", 72.5 + 1e-13},
                 {1, 5e-324, LaneGroup::kTraffic, 24.13, "hw_in_0", std::nan("")},
                 {2, -60.0, LaneGroup::kTraffic, 24.13, "hw_in_0", 540.0}};
  s1.inserted = {{2,
                  {Role::kTraffic, LaneGroup::kTraffic, -60.0, 24.13, 5.1,
                   config::TrafficPolicy::kRandom, 0.9}}};
  s1.merges = {{0, 0.0123456789}};
  s1.collisions = {{0, 1, 0, reward::CollisionKind::kMergePoint, 1.25},
                   {1, 2, 2, reward::CollisionKind::kInLane, 1e-5}};
  c.steps = {s0, s1};
  c.outcome = reward::Outcome::kCollision;
  c.front_merged = false;
  return c;
}

std::string message_of(std::string_view text, const std::string& file = "x.capture") {
  try {
    parse_capture(text, file);
  } catch (const CaptureError& e) {
    return e.what();
  }
  return "";
}

TEST(Capture, RoundTripsEveryFieldBitForBit) {
  const Capture c = sample_capture();
  const std::string text = serialize(c);
  const Capture back = parse_capture(text, "x.capture");
  EXPECT_EQ(back, c);
  EXPECT_TRUE(std::isnan(back.steps[1].actions[0].requested_mps2));
  EXPECT_EQ(back.steps[1].vehicles[1].x_m, 5e-324);  // a denormal survives
  EXPECT_EQ(back.steps[1].actions[1].requested_mps2, 0.1 + 0.2);
  EXPECT_EQ(back.episode_seed, 0xfedcba9876543210ULL);
  EXPECT_EQ(serialize(back), text);
}

TEST(Capture, AnUnderPoweredEgosLimitsRoundTripAndAreAbsentOtherwise) {
  Capture c = sample_capture();
  EXPECT_EQ(serialize(c).find("ego_limits"), std::string::npos);
  c.ego_limits = c.limits;
  c.ego_limits->a_min_mps2 = -3.0;
  c.ego_limits->a_max_mps2 = 2.0;
  const Capture back = parse_capture(serialize(c), "x.capture");
  EXPECT_EQ(back, c);
  ASSERT_TRUE(back.ego_limits.has_value());
  EXPECT_EQ(back.ego_limits->a_max_mps2, 2.0);
  EXPECT_EQ(back.ego_limits->dt_s, c.limits.dt_s);
}

TEST(Capture, IsJsonLinesWithHeaderStepsOutcomeAndEnd) {
  const std::string text = serialize(sample_capture());
  EXPECT_EQ(text.rfind("{", 0), 0u);
  EXPECT_THAT(text, ::testing::HasSubstr("\"format\":\"rampmerge-capture\""));
  EXPECT_THAT(text, ::testing::HasSubstr("\"version\":1"));
  EXPECT_THAT(text, ::testing::HasSubstr("\"at_fault_role\":\"ego\""));
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5);  // header, 2 steps, outcome, end
  EXPECT_EQ(text.back(), '\n');
}

TEST(Capture, EveryTruncationIsRefusedAsTruncatedOrDamaged) {
  const std::string text = serialize(sample_capture());
  for (size_t n = 0; n < text.size(); ++n) {
    const std::string m = message_of(std::string_view(text).substr(0, n));
    ASSERT_FALSE(m.empty()) << "a capture cut to " << n << " of " << text.size()
                            << " bytes was accepted";
    EXPECT_THAT(m, ::testing::HasSubstr("x.capture")) << m;
    const bool named = m.find("truncated") != std::string::npos ||
                       m.find("damaged") != std::string::npos ||
                       m.find("empty") != std::string::npos;
    EXPECT_TRUE(named) << "cut at " << n << ": " << m;
  }
}

TEST(Capture, AChangedByteFailsTheChecksum) {
  std::string text = serialize(sample_capture());
  const size_t at = text.find("\"step\":1");
  ASSERT_NE(at, std::string::npos);
  const size_t digit = text.find("-27.4", at);
  ASSERT_NE(digit, std::string::npos);
  text[digit + 2] = '8';  // -28.4...: still valid JSON, same length
  const std::string m = message_of(text);
  EXPECT_THAT(m, ::testing::HasSubstr("corrupted")) << m;
  EXPECT_THAT(m, ::testing::HasSubstr("checksum")) << m;
}

TEST(Capture, AnotherVersionIsNamedAsSuch) {
  std::string text = serialize(sample_capture());
  const size_t at = text.find("\"version\":1");
  text.replace(at, 11, "\"version\":7");
  const std::string m = message_of(text, "old.capture");
  EXPECT_THAT(m, ::testing::HasSubstr("old.capture")) << m;
  EXPECT_THAT(m, ::testing::HasSubstr("format version 7")) << m;
  EXPECT_THAT(m, ::testing::HasSubstr("reads version 1")) << m;
}

TEST(Capture, OtherFilesAreNotCaptures) {
  EXPECT_THAT(message_of("{\"format\":\"something\",\"version\":1}\n"),
              ::testing::HasSubstr("not a rampmerge capture"));
  EXPECT_THAT(message_of("<?xml version=\"1.0\"?>\n<fcd-export/>\n"),
              ::testing::HasSubstr("not a rampmerge capture"));
  EXPECT_THAT(message_of(""), ::testing::HasSubstr("empty"));
}

TEST(Capture, LoadNamesAMissingFile) {
  try {
    load_capture("/nonexistent/dir/a.capture");
    FAIL() << "no error";
  } catch (const CaptureError& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("/nonexistent/dir/a.capture"));
  }
}

TEST(Capture, SaveAndLoadAgree) {
  const fs::path f =
      fs::temp_directory_path() / ("rampmerge_capture_" + std::to_string(::getpid())) / "a.capture";
  save_capture(f, sample_capture());
  EXPECT_EQ(load_capture(f), sample_capture());
  fs::remove_all(f.parent_path());
}

TEST(Capture, FinalCollisionsAndSpecsOfInsertedSlots) {
  const Capture c = sample_capture();
  EXPECT_EQ(c.final_collisions().size(), 2u);
  ASSERT_NE(c.spec(2), nullptr);
  EXPECT_DOUBLE_EQ(c.spec(2)->length_m, 5.1);
  EXPECT_EQ(c.spec(3), nullptr);
  EXPECT_EQ(c.num_steps(), 1);
}

TEST(Capture, StateAfterAStepIsItsRecordsWithTheirSpecs) {
  const Capture c = sample_capture();
  const scenario::TrafficSnapshot s = c.state_after(1);
  EXPECT_EQ(s.step, 1);
  ASSERT_EQ(s.vehicles.size(), 3u);
  EXPECT_EQ(s.vehicles[0],
            (scenario::VehicleState{0, Role::kEgo, LaneGroup::kRamp, -27.5 + 1e-13, 25.0, 5.0}));
  // the stream vehicle inserted in step 1 takes its role and length from its insert record
  EXPECT_EQ(s.vehicles[2],
            (scenario::VehicleState{2, Role::kTraffic, LaneGroup::kTraffic, -60.0, 24.13, 5.1}));
  EXPECT_EQ(c.state_after(0).vehicles.size(), 2u);
}

TEST(Capture, Fnv1a64MatchesKnownVectors) {
  EXPECT_EQ(fnv1a64_hex(""), "cbf29ce484222325");
  EXPECT_EQ(fnv1a64_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a64_hex("foobar"), "85944171f73967e8");
}

TEST(CaptureNames, LeadFromATableCellToItsFile) {
  EXPECT_EQ(test_capture_name({5.0, 30.0, -10.0}, config::TrafficPolicy::kRandom, 7),
            "gap5_L30_d-10_random_07");
  EXPECT_EQ(test_capture_name({100.0, 125.0, 0.0}, config::TrafficPolicy::kConstant, 0),
            "gap100_L125_d0_constant_00");
  EXPECT_EQ(test_capture_name({12.5, 30.0, -0.0}, config::TrafficPolicy::kReactive, 123),
            "gap12.5_L30_d0_reactive_123");
  EXPECT_EQ(run_capture_name("simulate", 17), "simulate_000017");
  EXPECT_EQ(run_capture_name("train", 1234567), "train_1234567");
}

TEST(CaptureRules, KeepAndDue) {
  using reward::Outcome;
  EXPECT_TRUE(should_keep(Keep::kAll, Outcome::kSuccess));
  EXPECT_TRUE(should_keep(Keep::kCollisions, Outcome::kCollision));
  EXPECT_TRUE(should_keep(Keep::kCollisions, Outcome::kTrafficCollision));
  EXPECT_FALSE(should_keep(Keep::kCollisions, Outcome::kSuccess));
  EXPECT_FALSE(should_keep(Keep::kCollisions, Outcome::kStall));
  EXPECT_FALSE(capture_due(0, 0));
  EXPECT_FALSE(capture_due(0, 3));
  EXPECT_TRUE(capture_due(2, 3));
  EXPECT_TRUE(capture_due(5, 3));
  EXPECT_TRUE(capture_due(0, 1));
}

TEST(Frames, PngSizeReadsTheHeaderAndClearFramesTouchesOnlyFrames) {
  const fs::path dir =
      fs::temp_directory_path() / ("rampmerge_frames_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const unsigned char png[24] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13,
                                 'I',  'H', 'D', 'R', 0,    0,    0x01, 0x40, 0, 0, 0, 0xb4};
  std::ofstream(frame_path(dir, 1), std::ios::binary)
      .write(reinterpret_cast<const char*>(png), sizeof png);
  std::ofstream(dir / "notes.txt") << "keep me";
  std::ofstream(dir / "frame_12.png") << "not a frame name";
  const auto size = png_size(frame_path(dir, 1));
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(size->first, 320);
  EXPECT_EQ(size->second, 180);
  EXPECT_FALSE(png_size(dir / "notes.txt").has_value());
  EXPECT_EQ(frame_path(dir, 1).filename(), "frame_000001.png");
  EXPECT_EQ(clear_frames(dir), 1);
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  EXPECT_TRUE(fs::exists(dir / "frame_12.png"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rampmerge::replay
