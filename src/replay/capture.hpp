#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/kinematics.hpp"
#include "reward/events.hpp"
#include "reward/reward.hpp"
#include "scenario/geometry.hpp"
#include "scenario/scenario.hpp"
#include "scenario/snapshot.hpp"

namespace rampmerge::replay {

// The first line of every capture names the format and its version.
inline constexpr std::string_view kCaptureFormat = "rampmerge-capture";
inline constexpr int kCaptureVersion = 1;
inline constexpr std::string_view kCaptureExtension = ".capture";

// The network an episode ran on: enough to find it again and to refuse another one.
struct NetworkInfo {
  std::string name;                      // the network folder's name ("taper")
  std::string dir;                       // where the folder was when the episode ran (absolute)
  std::string net_file;                  // the .net.xml's file name inside it
  std::string net_hash;                  // fnv1a64 (hex) of the .net.xml's bytes
  std::vector<std::string> merge_lanes;  // geometry.toml, as loaded
  std::vector<std::string> traffic_lanes;
  std::string goal_lane;
  double goal_pos_m = 0.0;
  std::string merge_target_lane;
  // SUMO route files of SUMO-driven background traffic (geometry.toml `routes`): file names in
  // the folder and their fnv1a64 hashes. That traffic is not captured: it never enters the
  // bridge's lanes, and a replay's fresh SUMO starts it anew.
  std::vector<std::string> route_files;
  std::vector<std::string> route_hashes;

  bool operator==(const NetworkInfo&) const = default;
};

// The acceleration one vehicle asked for in a step, and the one the environment applied (clipped
// to the action bounds; NaN asks read as 0).
struct ActionRecord {
  int slot = -1;
  double requested_mps2 = 0.0;  // NaN when the policy asked for something that is not a number
  double applied_mps2 = 0.0;

  bool operator==(const ActionRecord& o) const;  // NaN equals NaN
};

// One vehicle after a step. The SUMO lane and lane position are derived from x through the
// network's layout (the upstream lane at a lane boundary), for cross-reference with SUMO's FCD.
struct VehicleRecord {
  int slot = -1;
  double x_m = 0.0;
  scenario::LaneGroup lane = scenario::LaneGroup::kTraffic;
  double speed_mps = 0.0;
  std::string sumo_lane;
  double lane_pos_m = 0.0;  // NaN when x lies off the layout's lanes

  bool operator==(const VehicleRecord& o) const;  // NaN equals NaN
};

// A vehicle that entered during the episode (the full scene's regenerating stream).
struct InsertRecord {
  int slot = -1;
  scenario::VehicleSpec spec;

  bool operator==(const InsertRecord&) const = default;
};

// One step: the actions applied in it, the stream vehicles inserted after it, every vehicle
// present after it, and its events. Step 0 is the start state (no actions, no events).
struct StepRecord {
  int step = 0;
  std::vector<ActionRecord> actions;
  std::vector<InsertRecord> inserted;
  std::vector<VehicleRecord> vehicles;
  std::vector<reward::Merge> merges;
  std::vector<reward::Collision> collisions;

  bool operator==(const StepRecord&) const = default;
};

// A whole captured episode: where and how it ran, every step, and how it ended.
struct Capture {
  int version = kCaptureVersion;
  std::string name;               // the episode's name, also the file's stem
  std::string source;             // the command that ran it: simulate, test, train, ...
  std::string rampmerge_version;  // "0.1.0 (git sha)"
  std::string sumo_version;
  NetworkInfo network;
  std::string config_hash;         // config::config_hash of the run's resolved config
  std::string config_toml;         // the resolved config itself (config::to_toml)
  uint64_t run_seed = 0;           // the config's seed
  uint64_t episode_seed = 0;       // the seed MergeEnv::reset got
  uint64_t sumo_seed = 0;          // SUMO's --seed
  double sumo_start_time_s = 0.0;  // the capturing session's SUMO time when the episode began
  Limits limits;
  std::optional<Limits> ego_limits;  // the ego's own limits (test.ego_limits_mps2, or drawn)
  double collision_tolerance_m = 1e-6;
  int max_steps = 300;
  scenario::Scenario scenario;
  std::vector<StepRecord> steps;  // steps[k].step == k; steps[0] is the start
  reward::Outcome outcome = reward::Outcome::kRunning;
  bool front_merged = false;

  int num_steps() const { return steps.empty() ? 0 : static_cast<int>(steps.size()) - 1; }
  // The collisions that ended the episode (empty unless it ended in one).
  const std::vector<reward::Collision>& final_collisions() const;
  // The spec of any slot of the episode, initial or inserted; nullptr if unknown.
  const scenario::VehicleSpec* spec(int slot) const;
  // The recorded state after step `step` (0: the start) as a snapshot, the way the bridge reads
  // one: each vehicle's slot, role, lane, x, speed and length. Precondition: 0 <= step <=
  // num_steps().
  scenario::TrafficSnapshot state_after(int step) const;

  bool operator==(const Capture&) const = default;
};

// The capture as JSON lines: a header line, one line per step, an outcome line, and an end line
// holding the line count, byte count and FNV-1a checksum of everything before it.
std::string serialize(const Capture& capture);

// Parses a capture; `file` names it in messages.
// Throws: CaptureError naming the file: not a capture, a format version this build does not
// read, truncated (no end line, or fewer bytes than it says), corrupted (checksum), or malformed.
Capture parse_capture(std::string_view text, const std::string& file);

// Writes a capture atomically (write_file_atomic). Throws: IoError naming the file.
void save_capture(const std::filesystem::path& file, const Capture& capture);

// Reads and checks a capture. Throws: CaptureError (see parse_capture) or IoError.
Capture load_capture(const std::filesystem::path& file);

// FNV-1a 64-bit of bytes, as 16 hex digits.
std::string fnv1a64_hex(std::string_view bytes);

// The hash NetworkInfo::net_hash holds for a .net.xml. Throws: IoError naming the file.
std::string network_file_hash(const std::filesystem::path& net_file);

// The NetworkInfo of a loaded geometry (reads and hashes its .net.xml). Throws: IoError.
NetworkInfo network_info(const scenario::Geometry& geometry);

}  // namespace rampmerge::replay
