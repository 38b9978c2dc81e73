#include "scenario/geometry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"

namespace rampmerge::scenario {
namespace {

namespace fs = std::filesystem;
const fs::path kNetworks = fs::path(RAMPMERGE_SOURCE_DIR) / "sumo_networks";

// A copy of the taper folder with geometry.toml replaced by `toml`.
fs::path folder_with(const std::string& name, const std::string& toml) {
  const fs::path dir = fs::temp_directory_path() / ("rampmerge_geom_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(kNetworks / "taper" / "taper.net.xml", dir / "taper.net.xml");
  std::ofstream(dir / "geometry.toml") << toml;
  return dir;
}

std::string error_of(const fs::path& dir) {
  try {
    (void)load_geometry(dir);
  } catch (const NetworkError& e) {
    return e.what();
  }
  return "";
}

constexpr const char* kGood =
    "net = \"taper.net.xml\"\nmerge_lanes = [\"ramp_0\", \"acc_0\"]\n"
    "traffic_lanes = [\"hw_in_0\", \"acc_1\", \"hw_out_0\"]\ngoal_lane = \"acc_0\"\n"
    "goal_pos_m = 200.0\nmerge_target_lane = \"acc_1\"\n";

TEST(Geometry, TaperLoads) {
  const Geometry g = load_geometry(kNetworks / "taper");
  EXPECT_EQ(g.name, "taper");
  EXPECT_EQ(g.goal_lane, "acc_0");
  EXPECT_EQ(g.merge_lanes.back(), g.goal_lane);
  EXPECT_TRUE(fs::exists(g.net_file));
}

TEST(Geometry, InconsistentMetadataIsRefusedWithTheReason) {
  EXPECT_THAT(error_of("/nonexistent/net/folder"), ::testing::HasSubstr("does not exist"));
  std::string t = kGood;
  EXPECT_EQ(error_of(folder_with("ok", t)), "");
  {
    std::string bad = t;
    bad.replace(bad.find("goal_lane = \"acc_0\""), 19, "goal_lane = \"hw_in_0\"");
    EXPECT_THAT(error_of(folder_with("goal_off_ramp", bad)),
                ::testing::HasSubstr("the goal is not on the ramp lane"));
  }
  {
    std::string bad = t;
    bad.replace(bad.find("taper.net.xml"), 13, "other.net.xml");
    EXPECT_THAT(error_of(folder_with("net", bad)), ::testing::HasSubstr("does not exist"));
  }
  {
    std::string bad = t;
    bad.replace(bad.find("merge_target_lane = \"acc_1\""), 27, "merge_target_lane = \"acc_7\"");
    EXPECT_THAT(error_of(folder_with("target", bad)),
                ::testing::HasSubstr("not one of traffic_lanes"));
  }
  EXPECT_THAT(error_of(folder_with("unknown", t + "ramp = 3\n")),
              ::testing::HasSubstr("unknown key 'ramp'"));
  const fs::path empty = fs::temp_directory_path() / "rampmerge_geom_empty";
  fs::create_directories(empty);
  EXPECT_THAT(error_of(empty), ::testing::HasSubstr("has no geometry.toml"));
}

}  // namespace
}  // namespace rampmerge::scenario
