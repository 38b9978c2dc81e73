// tools/make_network: the shipped geometries are exactly what their recorded commands build, the
// defaults rebuild the paper's taper, and bad parameters are refused (netconvert in the loop).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "geometry/geometry_util.hpp"
#include "scenario/geometry.hpp"

namespace rampmerge::scenario {
namespace {

namespace fs = std::filesystem;
using testing::make_network;
using testing::networks_dir;
using testing::ShellResult;

// The XML element of `text` whose id is `id` (up to its closing '>'), or "".
std::string element_of(const std::string& text, const std::string& id) {
  const auto at = text.find("id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  return text.substr(at, text.find('>', at) - at);
}

TEST(MakeNetwork, ShippedGeometriesAreWhatTheirMakeShBuilds) {
  for (const auto& name : testing::generated_geometries()) {
    SCOPED_TRACE(name);
    const fs::path shipped = networks_dir() / name;
    ASSERT_TRUE(fs::is_regular_file(shipped / "make.sh"));
    const fs::path out = testing::fresh_dir("rebuild") / name;
    const ShellResult r =
        testing::shell("bash '" + (shipped / "make.sh").string() + "' '" + out.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    // the same files, byte for byte (the .net.xml without netconvert's dated header)
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(shipped))
      files.push_back(e.path().filename().string());
    std::vector<std::string> rebuilt;
    for (const auto& e : fs::directory_iterator(out))
      rebuilt.push_back(e.path().filename().string());
    std::sort(files.begin(), files.end());
    std::sort(rebuilt.begin(), rebuilt.end());
    EXPECT_EQ(rebuilt, files);
    for (const auto& f : files) {
      const bool net = f.ends_with(".net.xml");
      const std::string a = net ? testing::net_body(shipped / f) : testing::read_text(shipped / f);
      const std::string b = net ? testing::net_body(out / f) : testing::read_text(out / f);
      ASSERT_GT(a.size(), 50u) << f;
      EXPECT_EQ(a, b) << "sumo_networks/" << name << "/" << f << " is stale: run sumo_networks/"
                      << name << "/make.sh";
    }
  }
}

TEST(MakeNetwork, DefaultsWithNetconvertsJunctionLengthsRebuildThePapersTaper) {
  const fs::path out = testing::fresh_dir("taper") / "taper";
  const ShellResult r = make_network(out, "--junction-grid 0");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(testing::net_body(out / "taper.net.xml"),
            testing::net_body(networks_dir() / "taper" / "taper.net.xml"));
  // and the metadata it writes describes the same goal line
  const Geometry mine = load_geometry(out), shipped = load_geometry(networks_dir() / "taper");
  EXPECT_EQ(mine.merge_lanes, shipped.merge_lanes);
  EXPECT_EQ(mine.traffic_lanes, shipped.traffic_lanes);
  EXPECT_EQ(mine.goal_lane, shipped.goal_lane);
  EXPECT_EQ(mine.goal_pos_m, shipped.goal_pos_m);
  EXPECT_EQ(mine.merge_target_lane, shipped.merge_target_lane);
  EXPECT_THAT(r.out, ::testing::HasSubstr("ramp path 303.44 m before the goal line")) << r.out;
}

TEST(MakeNetwork, PinsJunctionLanesToExactBinaryFractions) {
  const fs::path out = testing::fresh_dir("grid") / "grid";
  ASSERT_EQ(make_network(out, "--ramp-radius 150 --join-angle 30 --ramp-length 200").exit_code, 0);
  const std::string con = testing::read_text(out / "grid.con.xml");
  EXPECT_THAT(con, ::testing::HasSubstr(
                       "from=\"ramp\" to=\"acc\" fromLane=\"0\" toLane=\"0\" length=\"3.75\""))
      << con;
  EXPECT_THAT(element_of(testing::read_text(out / "grid.net.xml"), ":merge_in_0_0"),
              ::testing::HasSubstr("length=\"3.75\""));
}

TEST(MakeNetwork, MultiLaneHighwayGetsBackgroundTrafficThatMayNotChangeIntoTheTrafficLane) {
  const Geometry g = load_geometry(testing::generated_geometry());
  ASSERT_EQ(g.route_files.size(), 1u);
  const std::string rou = testing::read_text(g.route_files[0]);
  EXPECT_THAT(rou, ::testing::HasSubstr("id=\"background_1\"")) << rou;
  EXPECT_THAT(rou, ::testing::HasSubstr("id=\"background_2\"")) << rou;
  EXPECT_THAT(rou, ::testing::Not(::testing::HasSubstr("id=\"background_3\""))) << rou;
  EXPECT_THAT(rou, ::testing::HasSubstr("departLane=\"1\""));
  // the lowest background lane of every edge forbids changing right, into the traffic lane
  const std::string net = testing::read_text(g.net_file);
  for (const char* lane : {"hw_in_1", "par_2", "acc_2", "hw_out_1"}) {
    EXPECT_THAT(element_of(net, lane), ::testing::HasSubstr("changeRight=\"emergency\"")) << lane;
  }
  for (const char* lane : {"hw_in_0", "acc_1", "hw_in_2"})
    EXPECT_THAT(element_of(net, lane), ::testing::Not(::testing::HasSubstr("changeRight"))) << lane;
  EXPECT_EQ(g.merge_lanes, (std::vector<std::string>{"ramp_0", "par_0", "acc_0"}));
  EXPECT_EQ(g.traffic_lanes, (std::vector<std::string>{"hw_in_0", "par_1", "acc_1", "hw_out_0"}));
  EXPECT_EQ(g.goal_pos_m, 50.0);  // taper 90 m, runout 40 m
}

TEST(MakeNetwork, RefusesARampPathShorterThanTheLargestL) {
  const fs::path out = testing::fresh_dir("short") / "short";
  const ShellResult r = make_network(out, "--ramp-length 40 --taper-length 90");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.out, ::testing::HasSubstr("the ramp path covers only 83.50 m before the goal line, "
                                          "less than --min-ramp-path 150.00 m"))
      << r.out;
  // allowed when asked for, e.g. for a config whose largest L is 80 m
  EXPECT_EQ(make_network(out, "--ramp-length 40 --taper-length 90 --min-ramp-path 80").exit_code,
            0);
}

TEST(MakeNetwork, RefusesParametersThatCannotMakeARoad) {
  const fs::path out = testing::fresh_dir("bad") / "bad";
  for (const auto& [args, msg] : std::vector<std::pair<std::string, std::string>>{
           {"--join-angle 95", "--join-angle must be in (0, 90) degrees"},
           {"--runout 3", "--runout must be at least 5.0 m"},
           {"--taper-length 40 --runout 50", "--taper-length must exceed --runout"},
           {"--highway-lanes 0", "--highway-lanes must be in [1, 6]"},
           {"--ramp-radius 20 --ramp-length 100", "the ramp would turn by 180 degrees or more"},
           {"--junction-grid 0.3", "--junction-grid must be 0 or a power of two"}}) {
    const ShellResult r = make_network(out, args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_THAT(r.out, ::testing::HasSubstr(msg)) << args << "\n" << r.out;
  }
}

TEST(MakeNetwork, HelpNamesEveryParameter) {
  const ShellResult r =
      testing::shell("/usr/bin/python3 '" + testing::make_network_tool().string() + "' --help");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* opt :
       {"--ramp-length", "--highway-lanes", "--join-angle", "--ramp-radius",
        "--acceleration-length", "--taper-length", "--runout", "--lane-width", "--highway-speed",
        "--ramp-speed", "--background-flow", "--junction-grid", "--min-ramp-path"}) {
    EXPECT_THAT(r.out, ::testing::HasSubstr(opt)) << opt;
  }
}

}  // namespace
}  // namespace rampmerge::scenario
