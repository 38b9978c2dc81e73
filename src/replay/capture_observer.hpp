#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "env/merge_env.hpp"
#include "env/runner.hpp"
#include "replay/capture.hpp"

namespace rampmerge::replay {

class FcdWriter;

// Which finished episodes a CaptureObserver writes.
enum class Keep {
  kAll,         // every episode (simulate; test --capture-all; train every N-th)
  kCollisions,  // episodes that ended in a collision: the ego's (collision) or among others
                // (traffic_collision); test --capture keeps these
};

// Whether an episode that ended with `outcome` is kept under `keep`.
bool should_keep(Keep keep, reward::Outcome outcome);

// Where and how a CaptureObserver writes.
struct CaptureOptions {
  std::filesystem::path dir;  // one <name>.capture per kept episode (created if missing)
  Keep keep = Keep::kAll;
  std::string source = "simulate";  // the command, recorded in each file
  // SUMO's own FCD output of each kept episode, written beside it as <name>.fcd.xml by a helper
  // process (`rampmerge replay - --fcd`) that replays the capture in a fresh SUMO (see FcdWriter).
  bool fcd = true;
  // The rampmerge binary for that helper; empty: this process's own executable.
  std::filesystem::path rampmerge_bin;
};

// Records episodes into capture files (replay/capture.hpp). Implements env::StepObserver, so it
// plugs into EpisodeRunner::run, or a loop calls on_reset/on_step itself. An episode is recorded
// only when it was armed with next_episode() before its reset; it is written when its last step
// ends it, if `keep` says so. Writes are atomic.
//
//   replay::CaptureObserver capture({.dir = dir, .keep = replay::Keep::kAll, .source = "simulate"},
//   env); capture.next_episode(replay::run_capture_name("simulate", i), seed); runner.run(env,
//   scenario, seed, controllers, &capture);
//   ...
//   capture.finish();  // waits for the FCD helper; the destructor does it too
class CaptureObserver final : public env::StepObserver {
 public:
  // Reads the environment's config, network and SUMO seed once.
  // Throws: IoError if the network file cannot be read or the folder cannot be created.
  CaptureObserver(CaptureOptions options, env::MergeEnv& env);
  ~CaptureObserver() override;

  CaptureObserver(const CaptureObserver&) = delete;
  CaptureObserver& operator=(const CaptureObserver&) = delete;

  // Arms the observer for the next reset: the episode's name (the file stem: letters, digits and
  // . _ - only) and the seed MergeEnv::reset gets. Throws: CaptureError for a bad name.
  void next_episode(std::string name, uint64_t seed);

  void on_reset(const env::MergeEnv& env) override;
  void on_step(const env::MergeEnv& env, std::span<const double> accel_by_slot) override;

  // The file the last finished episode went to (nullopt if it was not kept or not armed).
  const std::optional<std::filesystem::path>& last_written() const { return last_written_; }
  // Capture files written so far.
  int64_t written() const { return written_; }

  // Waits until the FCD helper has written every FCD file. Returns 0 if every FCD was written and
  // every capture replayed to its positions, else the helper's exit status (1: some FCD could not
  // be written; 4: some capture does not replay exactly); the helper names each on stderr.
  // Idempotent; the destructor calls it.
  int finish();

  const CaptureOptions& options() const { return options_; }

 private:
  void record_state(const env::MergeEnv& env, StepRecord& out) const;
  void write();

  CaptureOptions options_;
  Capture base_;  // the fields every episode shares (network, config, versions, limits)
  scenario::Layout layout_;
  sumo::SumoSession* session_ = nullptr;  // for the SUMO time at each episode's start
  std::unique_ptr<FcdWriter> fcd_;
  bool armed_ = false;
  bool recording_ = false;
  Capture current_;
  int known_slots_ = 0;
  std::optional<std::filesystem::path> last_written_;
  int64_t written_ = 0;
};

// The file stem of a standard-test episode, so that a table cell leads to its files:
// gap5_L30_d-10_random_07 (gap, L and d in metres; the policy; the episode within the cell).
std::string test_capture_name(const scenario::GridCell& cell, std::string_view traffic, int episode,
                              bool with_speed = false);
std::string test_capture_name(const scenario::GridCell& cell, config::TrafficPolicy policy,
                              int episode);

// The file stem of the episode-th episode (0-based) of a run: simulate_000017, train_249999.
std::string run_capture_name(std::string_view command, int64_t episode);

// Whether train captures its episode-th episode (0-based) with train.capture_every = every:
// episodes every-1, 2*every-1, ... (the N-th, 2N-th, ...); never when every is 0.
bool capture_due(int64_t episode, int64_t every);

}  // namespace rampmerge::replay
