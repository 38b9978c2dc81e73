// geometry.toml of every shipped geometry, and the metadata refusals that need no SUMO.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.hpp"
#include "geometry/geometry_util.hpp"
#include "scenario/geometry.hpp"

namespace rampmerge::scenario {
namespace {

namespace fs = std::filesystem;
using testing::networks_dir;

// A folder holding the taper_2lane network (net and route file) and `toml` as geometry.toml.
fs::path folder_with(const std::string& tag, const std::string& toml) {
  const fs::path dir = testing::fresh_dir("meta_" + tag);
  for (const char* f : {"taper_2lane.net.xml", "taper_2lane.rou.xml"}) {
    fs::copy_file(networks_dir() / "taper_2lane" / f, dir / f);
  }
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

const std::string kGood =
    "net = \"taper_2lane.net.xml\"\nroutes = [\"taper_2lane.rou.xml\"]\n"
    "merge_lanes = [\"ramp_0\", \"acc_0\"]\ntraffic_lanes = [\"hw_in_0\", \"acc_1\", "
    "\"hw_out_0\"]\n"
    "goal_lane = \"acc_0\"\ngoal_pos_m = 200.0\nmerge_target_lane = \"acc_1\"\n";

// `kGood` with one occurrence of `from` replaced by `to`.
std::string with(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(GeometryMetadata, EveryShippedGeometryLoads) {
  for (const auto& name : testing::shipped_geometries()) {
    SCOPED_TRACE(name);
    const Geometry g = load_geometry(networks_dir() / name);
    EXPECT_EQ(g.name, name);
    EXPECT_TRUE(fs::is_regular_file(g.net_file));
    EXPECT_EQ(g.merge_lanes.back(), g.goal_lane);
    EXPECT_NE(std::find(g.traffic_lanes.begin(), g.traffic_lanes.end(), g.merge_target_lane),
              g.traffic_lanes.end());
    // only the two-lane highway carries SUMO-driven traffic
    EXPECT_EQ(g.route_files.size(), name == "taper_2lane" ? 1u : 0u);
    for (const auto& f : g.route_files) EXPECT_TRUE(fs::is_regular_file(f)) << f;
  }
}

TEST(GeometryMetadata, EveryShippedGeometryHasAConfig) {
  for (const auto& [config, network] : {std::pair{"three_vehicle", "taper"},
                                        {"taper_2lane", "taper_2lane"},
                                        {"parallel", "parallel"},
                                        {"curved", "curved"}}) {
    const auto c = config::load_config(fs::path(RAMPMERGE_SOURCE_DIR) / "configs" /
                                       (std::string(config) + ".toml"));
    EXPECT_EQ(c.scene.network_dir.filename(), network) << config;
    EXPECT_EQ(c.scene.kind, config::SceneKind::kThreeVehicle) << config;
  }
}

TEST(GeometryMetadata, RouteFilesBecomeSumoOptions) {
  const Geometry two = load_geometry(networks_dir() / "taper_2lane");
  const auto o = sumo_options(two);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0], "--route-files");
  EXPECT_EQ(fs::path(o[1]), networks_dir() / "taper_2lane" / "taper_2lane.rou.xml");
  EXPECT_TRUE(sumo_options(load_geometry(networks_dir() / "taper")).empty());
  // one file name is accepted as well as a list
  const Geometry one = load_geometry(folder_with(
      "one", with("routes = [\"taper_2lane.rou.xml\"]", "routes = \"taper_2lane.rou.xml\"")));
  EXPECT_EQ(one.route_files, std::vector<fs::path>{one.dir / "taper_2lane.rou.xml"});
}

TEST(GeometryMetadata, GoalNotOnTheRampLaneIsRefusedWithTheReason) {
  EXPECT_EQ(error_of(folder_with("ok", kGood)), "");
  const std::string traffic =
      error_of(folder_with("goal_traffic", with("goal_lane = \"acc_0\"", "goal_lane = \"acc_1\"")));
  EXPECT_THAT(traffic, ::testing::HasSubstr("the goal is not on the ramp lane")) << traffic;
  EXPECT_THAT(traffic, ::testing::HasSubstr("it is one of traffic_lanes")) << traffic;
  const std::string early =
      error_of(folder_with("goal_early", with("goal_lane = \"acc_0\"", "goal_lane = \"ramp_0\"")));
  EXPECT_THAT(early, ::testing::HasSubstr("the goal is not on the ramp lane")) << early;
  EXPECT_THAT(early, ::testing::HasSubstr("comes before 'acc_0' in merge_lanes")) << early;
  const std::string elsewhere =
      error_of(folder_with("goal_else", with("goal_lane = \"acc_0\"", "goal_lane = \"acc_2\"")));
  EXPECT_THAT(elsewhere, ::testing::HasSubstr("it is not in merge_lanes at all")) << elsewhere;
}

TEST(GeometryMetadata, JunctionLanesAndRepeatedLanesAreRefused) {
  const std::string junction = error_of(folder_with(
      "junction", with("[\"ramp_0\", \"acc_0\"]", "[\"ramp_0\", \":merge_in_0_0\", \"acc_0\"]")));
  EXPECT_THAT(junction, ::testing::HasSubstr("names junction lane ':merge_in_0_0'")) << junction;
  EXPECT_THAT(junction, ::testing::HasSubstr("the bridge finds the junction lanes")) << junction;
  const std::string twice =
      error_of(folder_with("twice", with("[\"hw_in_0\", \"acc_1\", \"hw_out_0\"]",
                                         "[\"hw_in_0\", \"acc_1\", \"acc_1\", \"hw_out_0\"]")));
  EXPECT_THAT(twice, ::testing::HasSubstr("names lane 'acc_1' twice")) << twice;
}

TEST(GeometryMetadata, MissingOrMalformedRouteFilesAreRefused) {
  const std::string missing =
      error_of(folder_with("rou_missing", with("taper_2lane.rou.xml", "nothing.rou.xml")));
  EXPECT_THAT(missing, ::testing::HasSubstr("key 'routes' = \"nothing.rou.xml\": route file"))
      << missing;
  EXPECT_THAT(missing, ::testing::HasSubstr("does not exist")) << missing;
  const std::string type =
      error_of(folder_with("rou_type", with("routes = [\"taper_2lane.rou.xml\"]", "routes = 3")));
  EXPECT_THAT(type,
              ::testing::HasSubstr("key 'routes' must be a route file name or a list of them"))
      << type;
  const std::string inner =
      error_of(folder_with("rou_inner", with("[\"taper_2lane.rou.xml\"]", "[1]")));
  EXPECT_THAT(inner, ::testing::HasSubstr("key 'routes' must hold route file names")) << inner;
}

}  // namespace
}  // namespace rampmerge::scenario
