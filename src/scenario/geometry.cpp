#include "scenario/geometry.hpp"

#include <algorithm>

#include <toml++/toml.h>

#include "core/error.hpp"

namespace rampmerge::scenario {
namespace {

std::vector<std::string> lane_list(const toml::table& t, const std::string& file, const char* key) {
  const toml::array* a = t[key].as_array();
  if (a == nullptr || a->empty()) {
    throw NetworkError(file + ": key '" + key + "' must be a non-empty list of lane ids");
  }
  std::vector<std::string> out;
  for (const toml::node& n : *a) {
    const auto s = n.value_exact<std::string>();
    if (!s || s->empty())
      throw NetworkError(file + ": key '" + key + "' must hold lane id strings");
    if ((*s)[0] == ':') {
      throw NetworkError(
          file + ": key '" + key + "' names junction lane '" + *s +
          "': list only the lanes of normal edges, the bridge finds the junction lanes "
          "between them");
    }
    if (std::find(out.begin(), out.end(), *s) != out.end()) {
      throw NetworkError(file + ": key '" + key + "' names lane '" + *s + "' twice");
    }
    out.push_back(*s);
  }
  return out;
}

// `routes`: one file name or a list of them, relative to the folder; each must exist.
std::vector<std::filesystem::path> route_list(const toml::table& t, const std::string& file,
                                              const std::filesystem::path& dir) {
  std::vector<std::string> names;
  if (!t.contains("routes")) return {};
  if (const auto one = t["routes"].value_exact<std::string>()) {
    names.push_back(*one);
  } else if (const toml::array* a = t["routes"].as_array()) {
    for (const toml::node& n : *a) {
      const auto s = n.value_exact<std::string>();
      if (!s) throw NetworkError(file + ": key 'routes' must hold route file names (strings)");
      names.push_back(*s);
    }
  } else {
    throw NetworkError(file + ": key 'routes' must be a route file name or a list of them");
  }
  std::vector<std::filesystem::path> out;
  for (const auto& n : names) {
    std::error_code ec;
    const auto p = (dir / n).lexically_normal();
    if (n.empty() || !std::filesystem::is_regular_file(p, ec)) {
      throw NetworkError(file + ": key 'routes' = \"" + n + "\": route file '" + p.string() +
                         "' does not exist");
    }
    if (n.find(',') != std::string::npos) {
      throw NetworkError(file + ": key 'routes' = \"" + n +
                         "\": SUMO cannot load a file name with a comma");
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace

Geometry load_geometry(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw NetworkError("network folder '" + dir.string() + "' does not exist");
  const fs::path meta = dir / "geometry.toml";
  const std::string file = meta.string();
  if (!fs::is_regular_file(meta, ec)) {
    throw NetworkError(
        "network folder '" + dir.string() +
        "' has no geometry.toml (it names the ramp lane, the traffic lane and the goal line)");
  }
  toml::table t;
  try {
    t = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    throw NetworkError(file + ":" + std::to_string(e.source().begin.line) +
                       ": not valid TOML: " + std::string(e.description()));
  }
  static const char* kKeys[] = {"net",        "merge_lanes",       "traffic_lanes", "goal_lane",
                                "goal_pos_m", "merge_target_lane", "description",   "routes"};
  for (const auto& [k, v] : t) {
    if (std::find(std::begin(kKeys), std::end(kKeys), k.str()) == std::end(kKeys)) {
      throw NetworkError(file + ": unknown key '" + std::string(k.str()) + "'");
    }
  }

  Geometry g;
  g.dir = fs::absolute(dir).lexically_normal();
  g.name = g.dir.filename().string();
  const auto net = t["net"].value_exact<std::string>();
  if (!net) throw NetworkError(file + ": key 'net' (the .net.xml file name) is missing");
  g.net_file = (g.dir / *net).lexically_normal();
  if (!fs::is_regular_file(g.net_file, ec)) {
    throw NetworkError(file + ": key 'net' = \"" + *net + "\": network file '" +
                       g.net_file.string() + "' does not exist");
  }
  g.merge_lanes = lane_list(t, file, "merge_lanes");
  g.traffic_lanes = lane_list(t, file, "traffic_lanes");
  const auto goal = t["goal_lane"].value_exact<std::string>();
  if (!goal) throw NetworkError(file + ": key 'goal_lane' is missing");
  g.goal_lane = *goal;
  const auto pos = t["goal_pos_m"].value<double>();
  if (!pos || !(*pos >= 0.0)) throw NetworkError(file + ": key 'goal_pos_m' must be a number >= 0");
  g.goal_pos_m = *pos;
  const auto target = t["merge_target_lane"].value_exact<std::string>();
  if (!target) throw NetworkError(file + ": key 'merge_target_lane' is missing");
  g.merge_target_lane = *target;
  g.route_files = route_list(t, file, g.dir);

  // consistency that needs no SUMO
  if (g.merge_lanes.back() != g.goal_lane) {
    const auto& m = g.merge_lanes;
    const std::string why =
        std::find(g.traffic_lanes.begin(), g.traffic_lanes.end(), g.goal_lane) !=
                g.traffic_lanes.end()
            ? "it is one of traffic_lanes"
        : std::find(m.begin(), m.end(), g.goal_lane) != m.end()
            ? "it comes before '" + m.back() + "' in merge_lanes, which must end at the goal lane"
            : "it is not in merge_lanes at all";
    throw NetworkError(file + ": the goal is not on the ramp lane: goal_lane '" + g.goal_lane +
                       "': " + why + "; the goal line sits on the last lane of merge_lanes ('" +
                       m.back() + "')");
  }
  if (std::find(g.traffic_lanes.begin(), g.traffic_lanes.end(), g.merge_target_lane) ==
      g.traffic_lanes.end()) {
    throw NetworkError(file + ": merge_target_lane '" + g.merge_target_lane +
                       "' is not one of traffic_lanes");
  }
  for (const auto& l : g.merge_lanes) {
    if (std::find(g.traffic_lanes.begin(), g.traffic_lanes.end(), l) != g.traffic_lanes.end()) {
      throw NetworkError(file + ": lane '" + l + "' is in both merge_lanes and traffic_lanes");
    }
  }
  return g;
}

std::vector<std::string> sumo_options(const Geometry& g) {
  if (g.route_files.empty()) return {};
  std::string files;
  for (const auto& f : g.route_files) files += (files.empty() ? "" : ",") + f.string();
  return {"--route-files", files};
}

const LaneSpan* Layout::locate(bool traffic_path, double x_m) const {
  const auto& path = traffic_path ? traffic : ramp;
  for (const LaneSpan& l : path) {
    if (x_m >= l.x_start_m && x_m <= l.x_start_m + l.length_m) return &l;
  }
  return nullptr;
}

}  // namespace rampmerge::scenario
