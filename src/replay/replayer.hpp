#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "replay/capture.hpp"
#include "reward/events.hpp"
#include "scenario/geometry.hpp"
#include "scenario/snapshot.hpp"
#include "sumo/bridge.hpp"

namespace rampmerge::replay {

// A replay matches its capture when no vehicle is further than this from its captured position.
inline constexpr double kReplayTolerance_m = 1e-6;

// How a replayed episode compared with its capture.
struct ReplayReport {
  int steps = 0;                      // steps replayed
  double max_position_error_m = 0.0;  // largest |x_replay - x_capture|, every vehicle and step
  int worst_step = -1;                // where it was (-1: every position matched exactly)
  int worst_slot = -1;
  double max_speed_error_mps = 0.0;
  reward::Outcome outcome = reward::Outcome::kRunning;  // the replay's own outcome
  bool front_merged = false;
  int mismatch_count = 0;  // differences other than position: vehicles, lanes, events, outcome
  std::vector<std::string> mismatches;  // the first few of them, in words

  bool matches(double tolerance_m = kReplayTolerance_m) const {
    return mismatch_count == 0 && max_position_error_m <= tolerance_m;
  }
};

// Lets a caller watch a replay (sumo-gui colours, frames, delay). Every hook may call the bridge.
class ReplayHooks {
 public:
  virtual ~ReplayHooks() = default;
  // After the start state is placed.
  virtual void on_start(sumo::Bridge& bridge, const Capture& capture) {
    (void)bridge;
    (void)capture;
  }
  // Before SUMO runs step `step` (1-based); the step's commands are set.
  virtual void before_step(sumo::Bridge& bridge, int step) {
    (void)bridge;
    (void)step;
  }
  // After step `step`: the replayed state (stream vehicles inserted) and the step's events.
  virtual void after_step(sumo::Bridge& bridge, const StepRecord& captured,
                          const scenario::TrafficSnapshot& replayed,
                          const reward::StepEvents& events) {
    (void)bridge;
    (void)captured;
    (void)replayed;
    (void)events;
  }
};

// Replays a captured episode through the bridge, the way MergeEnv runs one: places the start
// state, and in each step commands every present vehicle the speed clip(v + a dt, 0, v_max) of
// its captured applied acceleration, asks for the merge of a ramp vehicle that reaches the goal
// line, steps SUMO, re-detects the step's events, and inserts the stream vehicles the capture
// recorded. It compares every vehicle's position, speed and lane, every step's merges and
// collisions, and the outcome with the capture. It needs neither the policies nor the episode's
// random draws: the capture holds the actions and every inserted vehicle.
// Throws: SumoError if SUMO or the bridge refuses a command.
ReplayReport replay_episode(const Capture& capture, sumo::Bridge& bridge,
                            ReplayHooks* hooks = nullptr);

// The capture's network folder: `override_dir` if given, else the first of the recorded folder,
// ./sumo_networks/<name> and <source tree>/sumo_networks/<name> whose .net.xml has the recorded
// hash. Checks the .net.xml hash and geometry.toml against the capture.
// Throws: CaptureError naming `capture_file` when the network is missing or does not match;
// NetworkError for a broken geometry folder.
scenario::Geometry resolve_network(const Capture& capture, const std::string& capture_file,
                                   const std::filesystem::path& override_dir = {});

// How replay_in_sumo starts SUMO.
struct SumoReplayOptions {
  std::filesystem::path network_dir;   // empty: resolve_network's search
  bool gui = false;                    // sumo-gui in-process (needs a display)
  std::filesystem::path gui_settings;  // sumo-gui view settings file (empty: SUMO's default)
  std::filesystem::path fcd_output;    // SUMO's FCD of the replay, written atomically (empty: none)
};

// Starts a fresh SUMO session on the capture's network (SUMO seed and step length from the
// capture), replays the episode, closes the session and publishes the FCD file. A fresh session
// makes FCD time tau hold the state after step tau / dt.
// With `gui` the sumo-gui session is left open (SUMO 1.15 can hang closing one; see the .cpp):
// the caller must end the process with std::_Exit once its output is written, and cannot start
// another session in this process.
// Throws: CaptureError, NetworkError, SumoError, IoError.
ReplayReport replay_in_sumo(const Capture& capture, const std::string& capture_file,
                            const SumoReplayOptions& options, ReplayHooks* hooks = nullptr);

}  // namespace rampmerge::replay
