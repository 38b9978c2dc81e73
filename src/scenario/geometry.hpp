#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rampmerge::scenario {

// Where things are in a network folder, read from its geometry.toml. Lane ids live only here
// (and in the network), never in src/: another geometry is another folder.
struct Geometry {
  std::filesystem::path dir;               // the network folder
  std::filesystem::path net_file;          // its .net.xml
  std::string name;                        // folder name, for messages and captures
  std::vector<std::string> merge_lanes;    // the ramp path up to the goal lane, upstream first
  std::vector<std::string> traffic_lanes;  // the traffic lane path, upstream first
  std::string goal_lane;                   // lane holding the goal line: the last of merge_lanes
  double goal_pos_m = 0.0;                 // goal line position along goal_lane
  std::string merge_target_lane;  // traffic lane a merging vehicle moves to (beside the goal)
  std::vector<std::filesystem::path> route_files;  // SUMO route files the session loads
                                                   // (SUMO-driven background traffic); empty: none

  bool operator==(const Geometry&) const = default;
};

// Reads and checks `dir`/geometry.toml and that the network file exists. Lane connectivity and
// lengths are checked when SUMO has loaded the network (sumo::Bridge).
// Throws: NetworkError naming the folder and what is missing or inconsistent.
Geometry load_geometry(const std::filesystem::path& dir);

// The SUMO options a session needs for this network beyond its net file: `--route-files` when
// geometry.toml names route files, else nothing. Append them to SessionOptions::extra_args.
std::vector<std::string> sumo_options(const Geometry& geometry);

// One lane of a path, with where it sits along x.
struct LaneSpan {
  std::string id;
  bool traffic = false;  // in the traffic path (else the ramp path)
  double x_start_m = 0;  // x of the lane's start (position 0)
  double length_m = 0;
  int index = 0;  // lane index on its edge

  bool operator==(const LaneSpan&) const = default;
};

// The x coordinate laid over a network: every lane of both paths, internal junction lanes
// included, with its x offset. Built from the network itself by the bridge.
struct Layout {
  std::vector<LaneSpan> ramp;     // upstream first; ends at the goal lane
  std::vector<LaneSpan> traffic;  // upstream first
  int merge_target_index = 0;     // lane index of merge_target_lane on the goal edge

  double ramp_start_x() const { return ramp.empty() ? 0.0 : ramp.front().x_start_m; }
  double ramp_end_x() const {
    return ramp.empty() ? 0.0 : ramp.back().x_start_m + ramp.back().length_m;
  }
  double traffic_start_x() const { return traffic.empty() ? 0.0 : traffic.front().x_start_m; }
  double traffic_end_x() const {
    return traffic.empty() ? 0.0 : traffic.back().x_start_m + traffic.back().length_m;
  }

  // The lane of a path that holds x (the upstream one at a boundary), or nullptr off the path.
  const LaneSpan* locate(bool traffic_path, double x_m) const;

  bool operator==(const Layout&) const = default;
};

}  // namespace rampmerge::scenario
