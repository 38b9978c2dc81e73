// Captures through the real environment, replays through the real `rampmerge replay` (SUMO in the
// loop), and the errors a user can meet. Every test runs in its own process (one libsumo each).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <png.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "env/runner.hpp"
#include "policy/policy.hpp"
#include "replay/capture.hpp"
#include "replay/capture_observer.hpp"
#include "replay/fcd_writer.hpp"
#include "replay/replayer.hpp"
#include "replay/video.hpp"
#include "run_command.hpp"
#include "safety/rss.hpp"
#include "scenario/geometry.hpp"
#include "scenario/scenario.hpp"
#include "sumo/bridge.hpp"
#include "sumo/gui.hpp"
#include "sumo/session.hpp"
#include "sumo_world.hpp"

namespace rampmerge {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::rampmerge_bin;
using testing::shipped_config;
using testing::slurp;

// Removes this process's temp folders when every test passed (they stay for a look otherwise).
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Passed()) return;
    const std::string suffix = "_" + std::to_string(::getpid());
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path(), ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("rampmerge_replay_", 0) == 0 && n.size() > suffix.size() &&
          n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0) {
        fs::remove_all(e.path(), ec);
      }
    }
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);

// A fresh temp folder for one test.
fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("rampmerge_replay_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs `rampmerge <args>` from the source folder under an environment prefix ("env -u DISPLAY").
CommandResult run_with_env(const std::string& env, const std::string& args) {
  const fs::path base = temp_dir("cmd");
  const std::string cmd = "cd '" RAMPMERGE_SOURCE_DIR "' && " + env + " '" + rampmerge_bin() +
                          "' " + args + " >'" + (base / "out").string() + "' 2>'" +
                          (base / "err").string() + "'";
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base / "out");
  r.err = slurp(base / "err");
  fs::remove_all(base);
  return r;
}
CommandResult run_rampmerge(const std::string& args) { return run_with_env("", args); }

// SUMO, bridge and environment for a config, as the commands build them.
using World = testing::SumoWorld;

struct Captured {
  std::vector<fs::path> files;
  std::vector<reward::Outcome> outcomes;  // of every episode run, kept or not
};

// Runs `episodes` episodes sampled as in training (random ego, constant and random traffic) in
// one SUMO session, capturing them into `dir`, as simulate --capture will.
Captured capture_episodes(const std::string& scene, int episodes, const fs::path& dir,
                          replay::Keep keep = replay::Keep::kAll, bool fcd = false,
                          const std::string& ego_policy = "random") {
  config::Config cfg = shipped_config(scene);
  cfg.sampling.traffic_policies = {config::TrafficPolicy::kConstant,
                                   config::TrafficPolicy::kRandom};
  World world(cfg);
  const Limits& lim = cfg.scene.limits;
  auto ego = policy::make_fixed_ego_policy(ego_policy, lim);
  auto constant = policy::make_traffic_policy(config::TrafficPolicy::kConstant, lim);
  auto random = policy::make_traffic_policy(config::TrafficPolicy::kRandom, lim);
  env::Controllers controllers;
  controllers.merge = ego.get();
  controllers.traffic = {constant.get(), random.get(), nullptr};

  replay::CaptureOptions options;
  options.dir = dir;
  options.keep = keep;
  options.source = "replay_test";
  options.fcd = fcd;
  options.rampmerge_bin = rampmerge_bin();
  replay::CaptureObserver capture(options, *world.env);
  env::EpisodeRunner runner;
  Captured out;
  for (int i = 0; i < episodes; ++i) {
    Rng draw(derive_seed(cfg.seed, "replay_test/scenario", uint64_t(i)));
    const auto sc = scenario::sample_training_scenario(cfg, draw);
    const uint64_t seed = derive_seed(cfg.seed, "replay_test/episode", uint64_t(i));
    capture.next_episode(replay::run_capture_name(scene, i), seed);
    const auto st = runner.run(*world.env, sc, seed, controllers, &capture);
    out.outcomes.push_back(st.outcome);
    if (capture.last_written()) out.files.push_back(*capture.last_written());
  }
  EXPECT_EQ(capture.finish(), 0) << "the FCD helper failed";
  return out;
}

std::string joined(const std::vector<fs::path>& files) {
  std::string s;
  for (const auto& f : files) s += " '" + f.string() + "'";
  return s;
}

// Replays every file headless through the real binary and checks each reproduces its capture.
void expect_headless_replays_match(const std::vector<fs::path>& files) {
  ASSERT_FALSE(files.empty());
  const auto r = run_rampmerge("replay --json" + joined(files));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::istringstream lines(r.out);
  std::string line;
  size_t n = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    const auto c = replay::load_capture(j["file"].get<std::string>());
    EXPECT_TRUE(j["matches"].get<bool>()) << line;
    EXPECT_LE(j["max_position_error_m"].get<double>(), 1e-6) << line;
    EXPECT_EQ(j["mismatch_count"], 0) << line;
    EXPECT_EQ(j["steps"].get<int>(), c.num_steps()) << line;
    EXPECT_EQ(j["replay_outcome"], j["outcome"]) << line;
    ++n;
  }
  EXPECT_EQ(n, files.size());
}

// An under-powered ego in test (test.ego_limits_mps2): the capture records its own limits, so the
// replay commands it as the test did (the step rule clips its asked +4 to +2).
TEST(Replay, AnUnderPoweredEgoInTestReplaysToTheCapturedPositions) {
  const auto dir = temp_dir("ego_limits");
  config::Config cfg = shipped_config("three_vehicle");
  cfg.test.ego_limits_mps2 = {-3.0, 2.0};
  World world(cfg);
  world.env->set_in_test(true);
  const Limits& lim = cfg.scene.limits;
  auto ego = policy::make_fixed_ego_policy("accel", lim);
  auto constant = policy::make_traffic_policy(config::TrafficPolicy::kConstant, lim);
  env::Controllers controllers;
  controllers.merge = ego.get();
  controllers.traffic = {constant.get(), nullptr, nullptr};
  replay::CaptureOptions options;
  options.dir = dir;
  options.keep = replay::Keep::kAll;
  options.source = "replay_test";
  options.rampmerge_bin = rampmerge_bin();
  replay::CaptureObserver capture(options, *world.env);
  env::EpisodeRunner runner;
  std::vector<fs::path> files;
  for (const double d : {-10.0, 0.0, 10.0}) {
    const auto sc = scenario::test_scenario(cfg, {25.0, 60.0, d}, config::TrafficPolicy::kConstant);
    capture.next_episode(replay::run_capture_name("ego_limits", int64_t(files.size())), 1);
    runner.run(*world.env, sc, 1, controllers, &capture);
    ASSERT_TRUE(capture.last_written());
    files.push_back(*capture.last_written());
  }
  EXPECT_EQ(capture.finish(), 0);
  const replay::Capture c = replay::load_capture(files[0]);
  ASSERT_TRUE(c.ego_limits.has_value());
  EXPECT_EQ(c.ego_limits->a_max_mps2, 2.0);
  EXPECT_EQ(c.ego_limits->a_min_mps2, -3.0);
  EXPECT_EQ(c.steps[1].actions[0].requested_mps2, 4.0);
  EXPECT_EQ(c.steps[1].actions[0].applied_mps2, 2.0);
  expect_headless_replays_match(files);
}

TEST(Replay, TwoVehicleEpisodesReplayToTheCapturedPositions) {
  const auto dir = temp_dir("2v");
  const auto c = capture_episodes("two_vehicle", 6, dir);
  ASSERT_EQ(c.files.size(), 6u);
  expect_headless_replays_match(c.files);
}

TEST(Replay, ThreeVehicleEpisodesReplayToTheCapturedPositions) {
  const auto dir = temp_dir("3v");
  const auto c = capture_episodes("three_vehicle", 8, dir);
  ASSERT_EQ(c.files.size(), 8u);
  expect_headless_replays_match(c.files);
}

TEST(Replay, FullSceneEpisodesWithRegeneratingStreamsReplayToTheCapturedPositions) {
  const auto dir = temp_dir("fs");
  const auto c = capture_episodes("full_scene", 6, dir);
  ASSERT_EQ(c.files.size(), 6u);
  // the stream's new vehicles (drawn from the episode's random stream, like the random policies'
  // actions) must be in the captures, or this test would not test them
  int inserted = 0, random_traffic = 0;
  for (const auto& f : c.files) {
    const auto cap = replay::load_capture(f);
    for (const auto& s : cap.steps) inserted += int(s.inserted.size());
    for (const auto& v : cap.scenario.vehicles)
      random_traffic += v.policy == config::TrafficPolicy::kRandom;
  }
  EXPECT_GT(inserted, 0);
  EXPECT_GT(random_traffic, 0);
  expect_headless_replays_match(c.files);
}

TEST(Replay, EpisodesBesideSumoDrivenBackgroundTrafficReplayToTheCapturedPositions) {
  // taper_2lane: SUMO drives a flow in the other highway lane; the capture does not hold it and
  // the replay's fresh SUMO starts it anew, which must not move the replayed vehicles
  const auto dir = temp_dir("bg");
  const auto c = capture_episodes("taper_2lane", 6, dir);
  ASSERT_EQ(c.files.size(), 6u);
  const auto cap = replay::load_capture(c.files.back());
  EXPECT_EQ(cap.network.route_files, std::vector<std::string>{"taper_2lane.rou.xml"});
  EXPECT_GT(cap.sumo_start_time_s, 1.0)
      << "the last episode should start well into the capturing session";
  expect_headless_replays_match(c.files);
}

TEST(Replay, InProcessReplayReportsZeroDeviationAndTheSameEvents) {
  const auto dir = temp_dir("inproc");
  const auto c = capture_episodes("three_vehicle", 12, dir, replay::Keep::kAll, false, "constant");
  ASSERT_EQ(c.files.size(), 12u);  // the world (and its SUMO) is gone: a fresh session may start
  bool collided = false;
  for (const auto& f : c.files) {
    const auto cap = replay::load_capture(f);
    collided = collided || !cap.final_collisions().empty();
    const auto r = replay::replay_in_sumo(cap, f.string(), {});
    EXPECT_EQ(r.max_position_error_m, 0.0) << f;
    EXPECT_EQ(r.max_speed_error_mps, 0.0) << f;
    EXPECT_EQ(r.mismatch_count, 0)
        << f << ": " << (r.mismatches.empty() ? "" : r.mismatches.front());
    EXPECT_EQ(r.outcome, cap.outcome) << f;
    EXPECT_EQ(r.steps, cap.num_steps());
  }
  EXPECT_TRUE(collided) << "no collision among the episodes: fault was not replayed";
}

TEST(Replay, AMovedPositionIsCaughtAndExitsNonZero) {
  const auto dir = temp_dir("tamper");
  const auto c = capture_episodes("three_vehicle", 1, dir);
  auto cap = replay::load_capture(c.files.at(0));
  ASSERT_GE(cap.num_steps(), 3);
  cap.steps[2].vehicles[0].x_m += 1e-3;  // a valid file (checksum recomputed) that does not replay
  replay::save_capture(c.files[0], cap);
  const auto r = run_rampmerge("replay '" + c.files[0].string() + "'");
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("largest position deviation 0.001 m at step 2, slot 0"))
      << r.out;
  EXPECT_THAT(r.out, ::testing::HasSubstr("DEVIATES")) << r.out;
  // an action changed on disk (asked for and applied alike) changes the motion from that step on
  cap = replay::load_capture(c.files[0]);
  cap.steps[2].vehicles[0].x_m -= 1e-3;
  const auto original = cap.steps[1].actions[0];
  const double other = original.applied_mps2 > 0 ? -5.0 : 4.0;
  cap.steps[1].actions[0].requested_mps2 = other;
  cap.steps[1].actions[0].applied_mps2 = other;
  replay::save_capture(c.files[0], cap);
  const auto a = run_rampmerge("replay --json '" + c.files[0].string() + "'");
  EXPECT_EQ(a.exit_code, 4) << a.out << a.err;
  const auto j = nlohmann::json::parse(a.out);
  EXPECT_GT(j["max_position_error_m"].get<double>(), 1e-3);
  // an applied action that is not what the step rule makes of the request is reported, while the
  // motion follows the request
  cap.steps[1].actions[0] = original;
  cap.steps[1].actions[0].applied_mps2 = other;
  replay::save_capture(c.files[0], cap);
  const auto m = run_rampmerge("replay --json '" + c.files[0].string() + "'");
  EXPECT_EQ(m.exit_code, 4) << m.out << m.err;
  const auto k = nlohmann::json::parse(m.out);
  EXPECT_EQ(k["max_position_error_m"].get<double>(), 0.0);
  EXPECT_GT(k["mismatch_count"].get<int>(), 0);  // the asked-for action does not clip to it
}

TEST(Replay, ATruncatedCaptureIsRefusedNamingTheFile) {
  const auto dir = temp_dir("trunc");
  const auto c = capture_episodes("three_vehicle", 1, dir);
  const std::string text = slurp(c.files.at(0));
  const fs::path cut = dir / "cut.capture";
  std::ofstream(cut, std::ios::binary) << text.substr(0, text.size() * 2 / 3);
  const auto r = run_rampmerge("replay '" + cut.string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr(cut.string())) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("is truncated")) << r.err;
}

TEST(Replay, AWrongFormatVersionIsRefusedNamingTheFile) {
  const auto dir = temp_dir("version");
  const auto c = capture_episodes("three_vehicle", 1, dir);
  std::string text = slurp(c.files.at(0));
  text.replace(text.find("\"version\":1"), 11, "\"version\":9");
  const fs::path future = dir / "future.capture";
  std::ofstream(future, std::ios::binary) << text;
  const auto r =
      run_rampmerge("replay --gui '" + future.string() + "'");  // refused before any GUI starts
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr(future.string())) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("capture format version 9")) << r.err;
}

TEST(Replay, ANetworkThatDoesNotMatchTheCaptureIsRefused) {
  const auto dir = temp_dir("net");
  const auto c = capture_episodes("three_vehicle", 1, dir);
  // the same network folder with one changed byte in the .net.xml
  const fs::path net = dir / "taper";
  fs::copy(testing::source_dir() / "sumo_networks" / "taper", net);
  std::ofstream(net / "taper.net.xml", std::ios::app) << "<!-- edited -->\n";
  const auto r =
      run_rampmerge("replay --network '" + net.string() + "' '" + c.files.at(0).string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr(c.files[0].string())) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("does not match network")) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr((net / "taper.net.xml").string())) << r.err;
  // the same .net.xml under another geometry.toml lays x differently
  fs::copy_file(testing::source_dir() / "sumo_networks/taper/taper.net.xml", net / "taper.net.xml",
                fs::copy_options::overwrite_existing);
  std::string g = slurp(net / "geometry.toml");
  g.replace(g.find("goal_pos_m = 200.0"), 18, "goal_pos_m = 190.0");
  std::ofstream(net / "geometry.toml") << g;
  const auto geo =
      run_rampmerge("replay --network '" + net.string() + "' '" + c.files[0].string() + "'");
  EXPECT_EQ(geo.exit_code, 1) << geo.out << geo.err;
  EXPECT_THAT(geo.err, ::testing::HasSubstr("goal_pos_m = 200")) << geo.err;
  // a capture whose network is nowhere
  auto cap = replay::load_capture(c.files[0]);
  cap.network.name = "no_such_network";
  cap.network.dir = (dir / "gone").string();
  const fs::path lost = dir / "lost.capture";
  replay::save_capture(lost, cap);
  const auto l = run_rampmerge("replay '" + lost.string() + "'");
  EXPECT_EQ(l.exit_code, 1) << l.out << l.err;
  EXPECT_THAT(l.err,
              ::testing::HasSubstr("ran on network 'no_such_network', which is not found here"))
      << l.err;
}

TEST(Capture, KeepCollisionsWritesExactlyTheCollidingEpisodes) {
  const auto dir = temp_dir("keep");
  const auto c =
      capture_episodes("three_vehicle", 20, dir, replay::Keep::kCollisions, false, "constant");
  int colliding = 0;
  for (auto o : c.outcomes) colliding += replay::should_keep(replay::Keep::kCollisions, o);
  ASSERT_GT(colliding, 0);
  ASSERT_LT(colliding, 20);
  EXPECT_EQ(int(c.files.size()), colliding);
  int on_disk = 0;
  for (const auto& e : fs::directory_iterator(dir)) on_disk += e.path().extension() == ".capture";
  EXPECT_EQ(on_disk, colliding);
  for (const auto& f : c.files) {
    const auto cap = replay::load_capture(f);
    EXPECT_FALSE(cap.final_collisions().empty()) << f;
  }
}

// Reads <timestep time="t"> ... <vehicle id=".." pos=".." lane=".."/> from an FCD file.
struct FcdRow {
  double time = 0, pos = 0;
  std::string id, lane;
};
std::vector<FcdRow> read_fcd(const fs::path& file) {
  std::vector<FcdRow> rows;
  const std::regex ts("<timestep time=\"([0-9.]+)\"");
  const std::regex veh("<vehicle id=\"([^\"]+)\".* pos=\"([-0-9.]+)\" lane=\"([^\"]+)\"");
  std::istringstream in(slurp(file));
  std::string line;
  double t = -1;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, ts)) t = std::stod(m[1]);
    if (std::regex_search(line, m, veh)) rows.push_back({t, std::stod(m[2]), m[1], m[3]});
  }
  return rows;
}

TEST(Capture, SumoFcdOfEachEpisodeIsWrittenBesideItAndAgreesStepByStep) {
  const auto dir = temp_dir("fcd");
  const auto c = capture_episodes("full_scene", 3, dir, replay::Keep::kAll, true);
  ASSERT_EQ(c.files.size(), 3u);
  int total_inserted = 0;
  for (const auto& f : c.files) {
    const fs::path fcd = replay::fcd_path_for(f);
    ASSERT_TRUE(fs::is_regular_file(fcd)) << fcd;
    EXPECT_THAT(slurp(fcd), ::testing::HasSubstr("</fcd-export>")) << "FCD not closed: " << fcd;
    const auto cap = replay::load_capture(f);
    const auto rows = read_fcd(fcd);
    ASSERT_FALSE(rows.empty()) << fcd;
    // FCD time tau holds the state after step tau / dt; ids are e<episode>.<slot>
    std::map<int, int> seen_per_step;
    for (const auto& row : rows) {
      const int k = int(std::lround(row.time / cap.limits.dt_s));
      ASSERT_GE(k, 1) << fcd << ": a vehicle at FCD time " << row.time;
      ASSERT_LE(k, cap.num_steps()) << fcd;
      const int slot = std::stoi(row.id.substr(row.id.find('.') + 1));
      const replay::VehicleRecord* rec = nullptr;
      for (const auto& v : cap.steps[size_t(k)].vehicles) {
        if (v.slot == slot) rec = &v;
      }
      ASSERT_NE(rec, nullptr) << fcd << ": slot " << slot << " at step " << k;
      if (row.lane == rec->sumo_lane) {
        EXPECT_NEAR(row.pos, rec->lane_pos_m, 0.0051) << fcd << " step " << k << " slot " << slot;
      }
      ++seen_per_step[k];
    }
    // SUMO writes step k's FCD during the step; a stream vehicle inserted after it shows from k + 1
    int inserted = 0;
    for (int k = 1; k <= cap.num_steps(); ++k) {
      const auto& s = cap.steps[size_t(k)];
      inserted += int(s.inserted.size());
      EXPECT_EQ(seen_per_step[k], int(s.vehicles.size() - s.inserted.size()))
          << fcd << " step " << k;
    }
    total_inserted += inserted;
  }
  EXPECT_GT(total_inserted, 0)
      << "no stream vehicle entered: the FCD of inserted vehicles was not checked";
}

TEST(Replay, FcdFlagWritesSumoFcdBesideTheCapture) {
  const auto dir = temp_dir("fcdflag");
  const auto c = capture_episodes("two_vehicle", 1, dir);
  const auto r = run_rampmerge("replay --fcd '" + c.files.at(0).string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const fs::path fcd = replay::fcd_path_for(c.files[0]);
  EXPECT_TRUE(fs::is_regular_file(fcd));
  EXPECT_THAT(r.out, ::testing::HasSubstr(fcd.string())) << r.out;
  EXPECT_FALSE(read_fcd(fcd).empty());
}

// Width and height from a PNG's IHDR, read here independently of the code under test.
std::pair<int, int> png_header_size(const fs::path& f) {
  const std::string b = slurp(f);
  if (b.size() < 24 || b.compare(1, 3, "PNG") != 0 || b.compare(12, 4, "IHDR") != 0)
    return {-1, -1};
  auto be = [&](size_t i) {
    return (int(uint8_t(b[i])) << 24) | (int(uint8_t(b[i + 1])) << 16) |
           (int(uint8_t(b[i + 2])) << 8) | int(uint8_t(b[i + 3]));
  };
  return {be(16), be(20)};
}

bool have_program(const char* name) {
  return std::system((std::string("command -v ") + name + " >/dev/null 2>&1").c_str()) == 0;
}

TEST(Replay, FramesUnderXvfbArePngsOfTheRequestedSizeOnePerStep) {
  if (!have_program("xvfb-run")) {
    GTEST_SKIP() << "xvfb-run is not installed (Debian package xvfb): sumo-gui frames cannot be "
                    "rendered here";
  }
  const auto dir = temp_dir("frames");
  const auto c = capture_episodes("three_vehicle", 1, dir);
  const auto cap = replay::load_capture(c.files.at(0));
  const fs::path frames = dir / "frames";
  // no display: the command runs itself under xvfb-run
  const auto r = run_with_env("env -u DISPLAY", "replay '" + c.files[0].string() + "' --frames '" +
                                                    frames.string() + "' --frame-size 320x180");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("the replay matches the capture")) << r.out;
  int n = 0;
  std::string first, last;
  for (int k = 1; k <= cap.num_steps(); ++k) {
    const fs::path f = replay::frame_path(frames, k);
    ASSERT_TRUE(fs::is_regular_file(f)) << f;
    EXPECT_GT(fs::file_size(f), 100u) << f;
    const auto [w, h] = png_header_size(f);
    EXPECT_EQ(w, 320) << f;
    EXPECT_EQ(h, 180) << f;
    (k == 1 ? first : last) = slurp(f);
    ++n;
  }
  EXPECT_EQ(n, cap.num_steps());
  EXPECT_FALSE(fs::exists(replay::frame_path(frames, cap.num_steps() + 1)));
  EXPECT_NE(first, last) << "the first and last frames are identical: the view did not change";
}

// A frame's pixels, RGB, row by row (libpng's simplified reader).
struct Rgb {
  int width = 0, height = 0;
  std::vector<uint8_t> px;  // 3 bytes a pixel
};
Rgb read_png(const fs::path& f) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  Rgb out;
  if (!png_image_begin_read_from_file(&image, f.c_str())) return out;
  image.format = PNG_FORMAT_RGB;
  out.px.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.px.data(), 0, nullptr)) {
    png_image_free(&image);
    return {};
  }
  out.width = int(image.width);
  out.height = int(image.height);
  return out;
}

// The pixels of one colour (each channel within `tol`): how many, and their mean column.
std::pair<int, double> pixels_of(const Rgb& img, sumo::Color c, int tol = 40) {
  int n = 0;
  double cols = 0.0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = &img.px[size_t(3 * (y * img.width + x))];
      if (std::abs(p[0] - c.r) <= tol && std::abs(p[1] - c.g) <= tol &&
          std::abs(p[2] - c.b) <= tol) {
        ++n;
        cols += x;
      }
    }
  }
  return {n, n ? cols / n : -1.0};
}

// What a replay frame shows (README "Captures and replay"): the goal line across both lanes, in
// the middle of the view when the tracked ego crosses it and ahead of it before; a merged ego
// in RSS violation in the violation colour, never on the ramp.
TEST(Replay, FramesShowTheGoalLineAndRssViolations) {
  if (!have_program("xvfb-run")) {
    GTEST_SKIP() << "xvfb-run is not installed (Debian package xvfb): sumo-gui frames cannot be "
                    "rendered here";
  }
  const sumo::Color goal{0, 230, 230}, violation{255, 0, 255};
  const auto dir = temp_dir("frame_pixels");
  const auto c = capture_episodes("three_vehicle", 1, dir, replay::Keep::kAll, false, "constant");
  const auto cap = replay::load_capture(c.files.at(0));
  const fs::path frames = dir / "frames";
  const auto r = run_with_env("env -u DISPLAY", "replay '" + c.files[0].string() + "' --frames '" +
                                                    frames.string() + "' --frame-size 480x270");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;

  // the ego's x and lane after each step, from the capture
  auto ego = [&](int k) -> const replay::VehicleRecord& {
    for (const auto& v : cap.steps[size_t(k)].vehicles)
      if (v.slot == 0) return v;
    throw std::runtime_error("no ego at step " + std::to_string(k));
  };
  int crossing = 1;
  for (int k = 1; k <= cap.num_steps(); ++k)
    if (std::abs(ego(k).x_m) < std::abs(ego(crossing).x_m)) crossing = k;
  ASSERT_LT(std::abs(ego(crossing).x_m), 3.0) << "the ego never reached the goal line";

  const Rgb at = read_png(replay::frame_path(frames, crossing));
  ASSERT_EQ(at.width, 480);
  const auto [n_at, col_at] = pixels_of(at, goal);
  EXPECT_GT(n_at, 20) << "no goal line in frame " << crossing;
  EXPECT_NEAR(col_at, at.width / 2.0, at.width * 0.15) << "frame " << crossing;
  // 10 m or more before the goal the line lies ahead of the ego: on one side of the centre
  // (about 4 px/m at this size and the default zoom, so 10 m is ~40 px), or out of view
  int ahead = 0, side = 0;
  for (int k = 1; k < crossing; ++k) {
    if (ego(k).x_m > -10.0) break;
    const auto [n, col] = pixels_of(read_png(replay::frame_path(frames, k)), goal);
    if (n == 0) continue;
    ++ahead;
    EXPECT_GT(std::abs(col - at.width / 2.0), at.width * 0.06) << "frame " << k;
    const int s = col > at.width / 2.0 ? 1 : -1;
    EXPECT_TRUE(side == 0 || side == s) << "frame " << k << ": the line changed sides";
    side = s;
  }
  EXPECT_GT(ahead, 0) << "the goal line is never in view before the ego reaches it";

  // RSS: violation colour exactly in the frames whose state has the merged ego in violation
  int violating = 0, on_ramp = 0;
  for (int k = 1; k <= cap.num_steps(); ++k) {
    const scenario::TrafficSnapshot snap = cap.state_after(k);
    const auto& e = ego(k);
    const bool merged = e.lane == scenario::LaneGroup::kTraffic;
    const bool violates =
        merged &&
        safety::check_in_traffic_lane(snap, *snap.find(0), safety::RssParams{}).violated();
    const auto [n, col] = pixels_of(read_png(replay::frame_path(frames, k)), violation, 30);
    if (violates) {
      ++violating;
      EXPECT_GT(n, 10) << "frame " << k << ": the ego violates RSS but is not drawn so";
    } else if (!merged) {
      ++on_ramp;
      EXPECT_EQ(n, 0) << "frame " << k << ": violation colour before the merge";
    }
  }
  EXPECT_GT(on_ramp, 0);
  EXPECT_GT(violating, 0) << "the constructed episode has no RSS violation to draw";
}

TEST(Replay, VideoIsAssembledWithFfmpegOrRefusedSayingItIsMissing) {
  const auto dir = temp_dir("video");
  const auto c = capture_episodes("two_vehicle", 1, dir);
  // without ffmpeg on PATH the command says so before doing anything
  const auto missing =
      run_with_env("PATH=/nonexistent", "replay '" + c.files.at(0).string() + "' --video '" +
                                            (dir / "a.mp4").string() + "'");
  EXPECT_EQ(missing.exit_code, 1) << missing.out << missing.err;
  EXPECT_THAT(missing.err, ::testing::HasSubstr("needs ffmpeg, which is not installed"))
      << missing.err;
  EXPECT_FALSE(fs::exists(dir / "a.mp4"));

  if (!have_program("ffmpeg") || !have_program("xvfb-run")) {
    GTEST_SKIP() << "ffmpeg or xvfb-run is not installed: the video itself is not checked here";
  }
  const auto r =
      run_with_env("env -u DISPLAY", "replay '" + c.files[0].string() + "' --video '" +
                                         (dir / "a.mp4").string() + "' --frame-size 320x180");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string mp4 = slurp(dir / "a.mp4");
  ASSERT_GT(mp4.size(), 100u);
  EXPECT_EQ(mp4.compare(4, 4, "ftyp"), 0) << "not an MP4 file";
  // the frames went to a temp folder that is gone again
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_THAT(e.path().filename().string(), ::testing::Not(::testing::HasSubstr(".frames")))
        << e.path();
  }
}

TEST(Replay, GuiWithoutADisplayIsRefusedClearly) {
  const auto dir = temp_dir("nodisplay");
  const auto c = capture_episodes("two_vehicle", 1, dir);
  const auto r = run_with_env("env -u DISPLAY", "replay --gui '" + c.files.at(0).string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("--gui needs a display")) << r.err;
}

}  // namespace
}  // namespace rampmerge
