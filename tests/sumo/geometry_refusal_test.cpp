// A network that does not fit is refused, with a message that says what is missing or
// inconsistent: each case against the network SUMO has loaded.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "core/error.hpp"
#include "geometry/geometry_sumo_world.hpp"

namespace rampmerge::sumo {
namespace {

namespace fs = std::filesystem;
using scenario::Geometry;

// The message of the NetworkError that building the bridge (and the environment) throws for
// `geometry`, after `edit` changed it, or "" if nothing is refused.
std::string refusal(const std::string& network, const std::function<void(Geometry&)>& edit,
                    bool with_routes = true) {
  const auto config = testing::config_on(testing::geometry_dir(network));
  Geometry g = scenario::load_geometry(config.scene.network_dir);
  edit(g);
  SessionOptions o;
  o.net_file = g.net_file;
  if (with_routes) o.extra_args = scenario::sumo_options(g);
  SumoSession session(o);
  try {
    Bridge bridge(session, g, config.scene.limits);
    env::MergeEnv env(config, bridge);
  } catch (const NetworkError& e) {
    return e.what();
  }
  return "";
}

TEST(GeometryRefusal, EveryShippedGeometryFits) {
  for (const auto& name : testing::shipped_geometries())
    EXPECT_EQ(refusal(name, [](Geometry&) {}), "") << name;
}

TEST(GeometryRefusal, BadLaneId) {
  const std::string lane = refusal("taper", [](Geometry& g) {
    g.merge_lanes = {"ramp_0", "acc_5"};
    g.goal_lane = "acc_5";
  });
  EXPECT_THAT(
      lane, ::testing::HasSubstr("geometry.toml: merge_lanes names lane 'acc_5', which is not in"));
  EXPECT_THAT(lane, ::testing::HasSubstr("(edge 'acc' has acc_0, acc_1)"));
  const std::string edge = refusal("taper", [](Geometry& g) { g.traffic_lanes[0] = "highway_0"; });
  EXPECT_THAT(edge, ::testing::HasSubstr("traffic_lanes names lane 'highway_0'"));
  EXPECT_THAT(edge, ::testing::HasSubstr("nor is any lane of an edge 'highway'"));
}

TEST(GeometryRefusal, LanesThatDontConnect) {
  const std::string order = refusal("taper", [](Geometry& g) {
    g.traffic_lanes = {"acc_1", "hw_in_0", "hw_out_0"};
  });
  EXPECT_THAT(order, ::testing::HasSubstr("traffic_lanes: the lanes don't connect: 'taper.net.xml' "
                                          "has no connection from 'acc_1' to 'hw_in_0'"));
  EXPECT_THAT(order, ::testing::HasSubstr("'acc_1' leads to hw_out_0"));
  // a lane left out: the ramp leads to the acceleration lane first
  const std::string skipped = refusal("parallel", [](Geometry& g) {
    g.merge_lanes = {"ramp_0", "acc_0"};
  });
  EXPECT_THAT(skipped, ::testing::HasSubstr(
                           "no connection from 'ramp_0' to 'acc_0' ('ramp_0' leads to par_0)"));
  // the acceleration lane ends: nothing follows it
  const std::string end = refusal("parallel", [](Geometry& g) {
    g.merge_lanes = {"ramp_0", "par_0", "acc_0", "hw_out_0"};
    g.goal_lane = "hw_out_0";
  });
  EXPECT_THAT(
      end, ::testing::HasSubstr(
               "no connection from 'acc_0' to 'hw_out_0' ('acc_0' leads nowhere: the lane ends)"));
}

TEST(GeometryRefusal, GoalNotOnTheRampLane) {
  // the goal on the ramp edge: no traffic lane beside it
  const std::string ramp = refusal("curved", [](Geometry& g) {
    g.merge_lanes = {"ramp_0"};
    g.goal_lane = "ramp_0";
    g.goal_pos_m = 150.0;
  });
  EXPECT_THAT(
      ramp,
      ::testing::HasSubstr(
          "merge_target_lane 'acc_1' is on edge 'acc', not beside the goal lane on edge 'ramp'"));
  // metadata that puts it in the traffic lane is refused before SUMO starts
  const fs::path dir = testing::fresh_dir("goal_traffic");
  fs::copy_file(testing::networks_dir() / "taper" / "taper.net.xml", dir / "taper.net.xml");
  std::string toml = testing::read_text(testing::networks_dir() / "taper" / "geometry.toml");
  toml.replace(toml.find("goal_lane = \"acc_0\""), 19, "goal_lane = \"acc_1\"");
  std::ofstream(dir / "geometry.toml") << toml;
  try {
    (void)scenario::load_geometry(dir);
    ADD_FAILURE() << "accepted";
  } catch (const NetworkError& e) {
    EXPECT_THAT(
        std::string(e.what()),
        ::testing::HasSubstr(
            "the goal is not on the ramp lane: goal_lane 'acc_1': it is one of traffic_lanes"));
  }
}

TEST(GeometryRefusal, RampShorterThanTheLargestLOfTheGrid) {
  // a generated taper whose ramp path holds 83.5 m before the goal line
  const fs::path dir = testing::fresh_dir("short") / "short";
  const auto r =
      testing::make_network(dir, "--ramp-length 40 --taper-length 90 --min-ramp-path 80");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto config = testing::config_on(dir);
  const Geometry g = scenario::load_geometry(dir);
  SessionOptions o;
  o.net_file = g.net_file;
  SumoSession session(o);
  Bridge bridge(session, g, config.scene.limits);
  try {
    env::MergeEnv env(config, bridge);
    ADD_FAILURE() << "accepted";
  } catch (const NetworkError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, ::testing::HasSubstr("the ramp is shorter than the largest L of the grid"));
    EXPECT_THAT(m, ::testing::HasSubstr("covers 83.5 m before the goal line"));
    EXPECT_THAT(m, ::testing::HasSubstr("asks for L = 150.0 m"));
  }
  // a config whose grid and sampling stay within the ramp runs
  config.sampling.ramp_length_m = {10.0, 80.0};
  config.test.ramp_lengths_m = {10.0, 40.0, 80.0};
  EXPECT_NO_THROW({ env::MergeEnv env(config, bridge); });
}

TEST(GeometryRefusal, FullSceneStreamLongerThanTheTrafficPath) {
  // the taper's traffic path covers [-1003.5, 1558] m (junction lanes included); a 900 m stream
  // extent asks for 1270 m behind the goal line in the test cell L = 150 m, d = 20 m
  auto config = testing::config_on(testing::networks_dir() / "taper");
  config.scene.kind = config::SceneKind::kFullScene;
  config.scene.stream_extent_m = 900.0;
  const Geometry g = scenario::load_geometry(testing::networks_dir() / "taper");
  SessionOptions o;
  o.net_file = g.net_file;
  SumoSession session(o);
  Bridge bridge(session, g, config.scene.limits);
  try {
    env::MergeEnv env(config, bridge);
    ADD_FAILURE() << "accepted";
  } catch (const NetworkError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, ::testing::HasSubstr("taper/geometry.toml: the traffic path is too short"));
    EXPECT_THAT(m, ::testing::HasSubstr("it covers [-1003.5, 1558.0] m, but test.* puts a "
                                        "traffic vehicle at x = -1270.0 m"));
    EXPECT_THAT(m, ::testing::HasSubstr("L + scene.stream_extent_m on both sides"));
  }
  // the default extent fits
  config.scene.stream_extent_m = 100.0;
  EXPECT_NO_THROW({ env::MergeEnv env(config, bridge); });
}

TEST(GeometryRefusal, GoalTooCloseToTheLaneEnd) {
  const std::string close = refusal("parallel", [](Geometry& g) { g.goal_pos_m = 72.0; });
  EXPECT_THAT(close,
              ::testing::HasSubstr("the goal line leaves only 3.000 m of lane 'acc_0' after it"));
  EXPECT_THAT(close,
              ::testing::HasSubstr("needs at least 5.000 m, or SUMO stops it at the lane end"));
  const std::string beyond = refusal("parallel", [](Geometry& g) { g.goal_pos_m = 80.0; });
  EXPECT_THAT(beyond,
              ::testing::HasSubstr(
                  "goal_pos_m = 80.000 lies beyond the end of goal lane 'acc_0' (75.000 m long)"));
}

TEST(GeometryRefusal, GoalAndTargetLanesDifferInLength) {
  // netconvert gives every lane of an edge the edge's length, but a net.xml edited by hand (or
  // by another tool) may not: the taper with its acceleration lane 2.5 m shorter than the lane
  // beside it
  const fs::path dir = testing::fresh_dir("unequal");
  const fs::path taper = testing::networks_dir() / "taper";
  std::string net = testing::read_text(taper / "taper.net.xml");
  const std::string lane = "<lane id=\"acc_0\" index=\"0\" speed=\"40.00\" length=\"250.00\"";
  ASSERT_THAT(net, ::testing::HasSubstr(lane));
  net.replace(net.find(lane), lane.size(),
              "<lane id=\"acc_0\" index=\"0\" speed=\"40.00\" length=\"247.50\"");
  std::ofstream(dir / "taper.net.xml") << net;
  fs::copy_file(taper / "geometry.toml", dir / "geometry.toml");

  const auto config = testing::config_on(dir);
  const Geometry g = scenario::load_geometry(dir);
  SessionOptions o;
  o.net_file = g.net_file;
  SumoSession session(o);
  try {
    Bridge bridge(session, g, config.scene.limits);
    ADD_FAILURE() << "accepted";
  } catch (const NetworkError& e) {
    EXPECT_THAT(
        std::string(e.what()),
        ::testing::HasSubstr(
            "goal lane 'acc_0' (247.500 m) and merge_target_lane 'acc_1' (250.000 m) differ "
            "in length, so x would jump at the merge; pin the edge length"));
  }
}

TEST(GeometryRefusal, MergeTargetNotNextToTheGoalLane) {
  const std::string far = refusal("taper_2lane", [](Geometry& g) {
    g.traffic_lanes = {"hw_in_1", "acc_2", "hw_out_1"};
    g.merge_target_lane = "acc_2";
  });
  EXPECT_THAT(far, ::testing::HasSubstr("merge_target_lane 'acc_2' (lane index 2) is not next to "
                                        "the goal lane 'acc_0' (lane index 0)"));
  const std::string elsewhere =
      refusal("taper", [](Geometry& g) { g.merge_target_lane = "hw_out_0"; });
  EXPECT_THAT(elsewhere, ::testing::HasSubstr("merge_target_lane 'hw_out_0' is on edge 'hw_out', "
                                              "not beside the goal lane on edge 'acc'"));
}

TEST(GeometryRefusal, RouteFilesTheSessionDidNotLoad) {
  const std::string m = refusal(
      "taper_2lane", [](Geometry&) {}, /*with_routes=*/false);
  EXPECT_THAT(m, ::testing::HasSubstr("key 'routes' names"));
  EXPECT_THAT(m, ::testing::HasSubstr("taper_2lane.rou.xml, but SUMO was started without them"));
  EXPECT_THAT(m, ::testing::HasSubstr(
                     "pass scenario::sumo_options(geometry) in SessionOptions::extra_args"));
}

}  // namespace
}  // namespace rampmerge::sumo
