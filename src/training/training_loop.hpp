#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "config/config.hpp"
#include "training/run_folder.hpp"
#include "training/trainer.hpp"

namespace rampmerge::training {

// What a `rampmerge train` call asks for.
struct TrainRequest {
  std::filesystem::path out;  // the run folder
  std::optional<std::filesystem::path>
      config;  // required unless resume (then checked against the run's)
  bool resume = false;
  std::optional<int64_t> episodes;          // overrides train.episodes
  std::optional<int64_t> checkpoint_every;  // overrides train.checkpoint_every
  std::optional<uint64_t> seed;             // overrides seed
  std::optional<double> minutes;  // a wall-time budget for the run's training (TimeBudget)
};

// A wall-time budget for a run's training (`train --minutes`). The training time spent so far is
// kept in DIR/time_budget.json, rewritten at every periodic checkpoint, so a resumed run spends
// only what is left. Once spent, the run ends after the episode in progress as if train.episodes
// had been that episode: a final checkpoint, scored as any other, and train.episodes in the run's
// config.toml set to it. The run is then the one `train --episodes N` gives (same metrics.csv and
// checkpoints); only where N falls depends on the machine.
struct TimeBudget {
  double minutes = 0.0;
  double spent_s = 0.0;  // training time of the earlier calls on this run
};

// The run's budget, if it has one. Throws: IoError if the file is unreadable or malformed.
std::optional<TimeBudget> read_time_budget(const RunFolder& run);
// Writes it atomically. Throws: IoError.
void write_time_budget(const RunFolder& run, const TimeBudget& budget);

// The config of a request: on resume the run's own config.toml (a --config given too must equal
// it but for train.episodes), else the file with the overrides; train.episodes from --episodes.
// The learner's hyperparameters are checked. Throws: ConfigError, IoError.
config::Config resolve_config(const TrainRequest& request);

// Opens the run folder of a resumed request, or creates it. Throws: IoError.
RunFolder open_run(const TrainRequest& request, const config::Config& config,
                   const std::string& sumo_version);

// Loads the newest readable checkpoint of `run` into `trainer` (unreadable ones are skipped and
// named in the log) and cuts metrics.csv back to its episodes. Throws: IoError, CheckpointError.
void resume_from_latest(Trainer& trainer, RunFolder& run);

// What the loop tells its caller.
struct LoopHooks {
  std::function<void(const EpisodeRecord&)> on_episode;  // after its metrics row
  std::function<void(const std::filesystem::path&)>
      on_checkpoint;  // a periodic checkpoint, written
  // Asked after each episode short of the last: true ends the run there (a time budget spent),
  // as if trainer.episodes_total() had been that episode.
  std::function<bool()> out_of_time = {};
};

// How the loop ended.
enum class LoopEnd { kDone, kInterrupted };

// Trains until trainer.episodes_total(): appends each episode's metrics row, writes a periodic
// checkpoint every train.checkpoint_every episodes and after the last one. SIGINT and SIGTERM
// (handled while the loop runs) finish the current episode, write resume.ckpt and return
// kInterrupted. A SUMO failure mid-episode drops that episode, writes resume.ckpt of the last
// complete one and throws a SumoError naming both. Throws: IoError, SumoError.
LoopEnd train_loop(Trainer& trainer, RunFolder& run, const config::TrainConfig& train,
                   const LoopHooks& hooks);

}  // namespace rampmerge::training
