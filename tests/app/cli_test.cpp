#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "run_command.hpp"

namespace rampmerge {
namespace {

namespace fs = std::filesystem;
using testing::run_rampmerge;

TEST(Cli, EveryCommandHasHelp) {
  const auto top = run_rampmerge("--help");
  EXPECT_EQ(top.exit_code, 0) << top.err;
  for (const char* cmd :
       {"simulate", "config", "train", "test", "ideal", "select", "replay", "sweep", "inspect"}) {
    if (top.out.find(std::string(cmd)) == std::string::npos) continue;  // not built yet
    const auto r = run_rampmerge(std::string(cmd) + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd << ": " << r.err;
    EXPECT_THAT(r.out, ::testing::HasSubstr("Usage")) << cmd;
  }
  EXPECT_THAT(top.out, ::testing::HasSubstr("simulate"));
}

// The project's scripts answer --help with their usage, and do nothing else (a script that
// ignored it would start installing, building or training and hit the timeout).
TEST(Cli, EveryScriptHasHelp) {
  for (const char* script :
       {"tools/install.sh", "tools/main_job.sh", "tools/test.sh", "tools/readme_keys.sh",
        "sumo_networks/build_net.sh", "sumo_networks/curved/make.sh",
        "sumo_networks/parallel/make.sh", "sumo_networks/taper_2lane/make.sh"}) {
    const std::string cmd =
        "cd '" RAMPMERGE_SOURCE_DIR "' && timeout 20 bash " + std::string(script) + " --help 2>&1";
    std::string out;
    int status = -1;
    if (FILE* p = ::popen(cmd.c_str(), "r")) {
      char buf[256];
      while (std::fgets(buf, sizeof buf, p)) out += buf;
      status = ::pclose(p);
    }
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << script << ": " << out;
    EXPECT_GT(out.size(), 40u) << script << " printed no usage";
    EXPECT_THAT(out, ::testing::Not(::testing::HasSubstr("Built target")))
        << script << " built instead of printing its usage";
  }
}

// Run folders and summaries record the SHA; a commit must not leave the build reporting the old
// one.
TEST(Cli, VersionNamesTheCheckedOutCommit) {
  const std::string git = "git -C '" RAMPMERGE_SOURCE_DIR "' rev-parse --short=12 HEAD 2>/dev/null";
  std::string sha;
  if (FILE* p = ::popen(git.c_str(), "r")) {
    char buf[64] = {};
    if (std::fgets(buf, sizeof buf, p)) sha = buf;
    ::pclose(p);
  }
  while (!sha.empty() && (sha.back() == '\n' || sha.back() == '\r')) sha.pop_back();
  if (sha.empty()) GTEST_SKIP() << "the source folder is not a git checkout";
  const auto r = run_rampmerge("--version");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::HasSubstr("(" + sha + ")")) << r.out << " vs HEAD " << sha;
}

TEST(Cli, SimulateJsonIsExactlyOneObjectWithTheCounts) {
  const auto r =
      run_rampmerge("simulate --config configs/three_vehicle.toml --episodes 30 --seed 4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws if stdout holds anything else
  ASSERT_TRUE(j.is_object());
  for (const char* k : {"episodes", "success", "collision", "stall", "steps", "wall_s"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["episodes"], 30);
  EXPECT_EQ(j["success"].get<int>() + j["collision"].get<int>() + j["stall"].get<int>() +
                j["traffic_collision"].get<int>(),
            30);
  EXPECT_GT(j["steps"].get<int>(), 30);
  // the same seed gives the same counts
  const auto again = nlohmann::json::parse(
      run_rampmerge("simulate --config configs/three_vehicle.toml --episodes 30 --seed 4 --json")
          .out);
  EXPECT_EQ(again["steps"], j["steps"]);
  EXPECT_EQ(again["collision"], j["collision"]);
}

TEST(Cli, SimulateRunsEveryShippedSceneAndPolicy) {
  for (const char* cfg : {"two_vehicle", "three_vehicle", "full_scene"}) {
    for (const char* ego : {"constant", "random", "accel", "brake"}) {
      const auto r = run_rampmerge(std::string("simulate --config configs/") + cfg +
                                   ".toml --episodes 5 --json --ego-policy " + ego);
      ASSERT_EQ(r.exit_code, 0) << cfg << " " << ego << ": " << r.err;
      EXPECT_EQ(nlohmann::json::parse(r.out)["episodes"], 5);
    }
  }
  const auto r = run_rampmerge(
      "simulate --config configs/three_vehicle.toml --episodes 3 --traffic-policy random");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, ::testing::HasSubstr("success"));
}

// Every variant config of configs/variants/ (the paper's Future Work, docs/results.md) runs
// through simulate: all of its episodes end, each with an outcome.
TEST(Cli, SimulateRunsEveryVariantConfig) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(RAMPMERGE_SOURCE_DIR "/configs/variants")) {
    if (e.path().extension() != ".toml") continue;
    ++n;
    const auto r = run_rampmerge("simulate --config " + e.path().string() + " --episodes 3 --json");
    ASSERT_EQ(r.exit_code, 0) << e.path() << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["episodes"], 3) << e.path();
    EXPECT_EQ(j["success"].get<int>() + j["collision"].get<int>() + j["stall"].get<int>() +
                  j["traffic_collision"].get<int>(),
              3)
        << e.path();
  }
  EXPECT_GE(n, 9);
}

// A config in a temp folder whose network points at the shipped taper network.
fs::path temp_config(const std::string& name, const std::string& body) {
  const fs::path p = fs::temp_directory_path() / ("rampmerge_cli_" + name + ".toml");
  std::ofstream(p) << "[scene]\nnetwork = \"" RAMPMERGE_SOURCE_DIR "/sumo_networks/taper\"\n"
                   << body;
  return p;
}

TEST(Cli, BadConfigValueIsRefusedNamingFileKeyAndValue) {
  const fs::path p = temp_config("range", "dt_s = 7\n");
  const auto r = run_rampmerge("simulate --config " + p.string() + " --episodes 1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, ::testing::HasSubstr(p.string())) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("scene.dt_s")) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("7")) << r.err;
  const auto u =
      run_rampmerge("simulate --config " + temp_config("unknown", "colour = \"red\"\n").string());
  EXPECT_NE(u.exit_code, 0);
  EXPECT_THAT(u.err, ::testing::HasSubstr("unknown key 'scene.colour'")) << u.err;
}

TEST(Cli, MissingNetworkIsReportedBeforeSumoStarts) {
  const fs::path dir = fs::temp_directory_path() / "rampmerge_cli_nonet";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "geometry.toml")
      << "net = \"gone.net.xml\"\nmerge_lanes = [\"a_0\"]\ntraffic_lanes = [\"b_0\"]\n"
         "goal_lane = \"a_0\"\ngoal_pos_m = 1.0\nmerge_target_lane = \"b_0\"\n";
  const fs::path cfg = fs::temp_directory_path() / "rampmerge_cli_nonet.toml";
  std::ofstream(cfg) << "[scene]\nnetwork = \"" << dir.string() << "\"\n";
  const auto r = run_rampmerge("simulate --config " + cfg.string() + " --episodes 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, ::testing::HasSubstr("gone.net.xml")) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("does not exist")) << r.err;
  EXPECT_THAT(r.err, ::testing::Not(::testing::HasSubstr("Process Error")))
      << "SUMO was started: " << r.err;
}

TEST(Cli, UsageErrorsExitNonZero) {
  EXPECT_NE(
      run_rampmerge("simulate --config configs/three_vehicle.toml --ego-policy fly").exit_code, 0);
  EXPECT_NE(run_rampmerge("simulate").exit_code, 0);
  EXPECT_NE(run_rampmerge("no-such-command").exit_code, 0);
}

}  // namespace
}  // namespace rampmerge
