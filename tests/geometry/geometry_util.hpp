#pragma once
// Test helpers for road geometries: the shipped folders, the generator, and a SUMO world that
// loads a network's own SUMO inputs (its route files), as app::make_world does.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "core/error.hpp"
#include "scenario/geometry.hpp"
#include "scratch.hpp"

namespace rampmerge::testing {

namespace fs = std::filesystem;

inline fs::path networks_dir() { return fs::path(RAMPMERGE_SOURCE_DIR) / "sumo_networks"; }
inline fs::path make_network_tool() {
  return fs::path(RAMPMERGE_SOURCE_DIR) / "tools" / "make_network";
}

// The geometries shipped in sumo_networks/ (folder names).
inline const std::vector<std::string>& shipped_geometries() {
  static const std::vector<std::string> kAll = {"taper", "taper_2lane", "parallel", "curved"};
  return kAll;
}

// The shipped geometries that tools/make_network built (each has a make.sh).
inline const std::vector<std::string>& generated_geometries() {
  static const std::vector<std::string> kAll = {"taper_2lane", "parallel", "curved"};
  return kAll;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A .net.xml without netconvert's leading comment (date, options, output path).
inline std::string net_body(const fs::path& p) {
  const std::string s = read_text(p);
  const auto end = s.find("-->");
  return end == std::string::npos ? s : s.substr(end + 3);
}

// A fresh, empty temporary folder unique to this process, removed at its exit.
inline fs::path fresh_dir(const std::string& tag) {
  const fs::path d = scratch_path("rampmerge_geo", tag);
  fs::create_directories(d);
  return d;
}

struct ShellResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

// Runs a shell command and captures what it prints.
inline ShellResult shell(const std::string& cmd) {
  static int counter = 0;
  const fs::path log =
      fs::temp_directory_path() /
      ("rampmerge_geo_sh_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const int status = std::system((cmd + " >'" + log.string() + "' 2>&1").c_str());
  ShellResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(log);
  fs::remove(log);
  return r;
}

// Runs tools/make_network into `folder` with `args`; the folder's name names the files.
inline ShellResult make_network(const fs::path& folder, const std::string& args) {
  return shell("/usr/bin/python3 '" + make_network_tool().string() + "' '" + folder.string() +
               "' " + args);
}

// A generated geometry unlike every shipped one: three highway lanes (two with SUMO-driven
// traffic), a parallel-type ramp that is curved and joins at 40 degrees, wider lanes, lower
// speed limits. Built once per process under a temporary folder named "generated".
inline fs::path generated_geometry() {
  static const fs::path dir = [] {
    const fs::path d = fresh_dir("gen") / "generated";
    const auto r =
        make_network(d,
                     "--highway-lanes 3 --background-flow 1500 --ramp-length 120 --ramp-radius 90 "
                     "--join-angle 40 --acceleration-length 120 --taper-length 90 --runout 40 "
                     "--lane-width 3.6 --highway-speed 30 --ramp-speed 20 --highway-in-length 900");
    if (r.exit_code != 0) throw Error("tools/make_network failed:\n" + r.out);
    return d;
  }();
  return dir;
}

// The folder of a geometry by name: a shipped one, or "generated".
inline fs::path geometry_dir(const std::string& name) {
  return name == "generated" ? generated_geometry() : networks_dir() / name;
}

// The shipped three-vehicle config moved onto another network folder.
inline config::Config config_on(const fs::path& network_dir,
                                config::SceneKind kind = config::SceneKind::kThreeVehicle) {
  config::Config c =
      config::load_config(fs::path(RAMPMERGE_SOURCE_DIR) / "configs" / "three_vehicle.toml");
  c.scene.network_dir = network_dir;
  c.scene.kind = kind;
  return c;
}

}  // namespace rampmerge::testing
