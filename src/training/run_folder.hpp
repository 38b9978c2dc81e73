#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "config/config.hpp"
#include "training/trainer.hpp"

namespace rampmerge::training {

// The columns of metrics.csv, one row per episode. Deterministic: no wall time.
inline constexpr const char* kMetricsHeader =
    "episode,global_step,steps,outcome,ego_return,front_return,traffic_return,sigma,critic_loss,"
    "actor_loss,traffic_sigma,traffic_critic_loss,traffic_actor_loss,merge_updates,traffic_updates,"
    "reactive_vehicles,ramp_length,differential,gap";

// One metrics.csv row (no newline).
std::string metrics_row(const EpisodeRecord& r);

// A training run's folder:
//   config.toml        the resolved config
//   run.json           rampmerge version and git SHA, SUMO version, seed, scene
//   metrics.csv        one row per episode
//   checkpoints/       ckpt_<episode>.ckpt every train.checkpoint_every episodes
//   resume.ckpt        the latest checkpoint of any kind (periodic, Ctrl-C, end)
// Every file is written atomically, except metrics.csv which is appended row by row and, on
// resume, cut back atomically to the rows of the checkpoint it resumes from.
class RunFolder {
 public:
  // A new run. Throws: IoError if `dir` already holds a run (use resume) or cannot be made.
  static RunFolder create(const std::filesystem::path& dir, const config::Config& config,
                          const std::string& sumo_version);
  // An existing run. Throws: IoError if `dir` holds no run.
  static RunFolder open(const std::filesystem::path& dir);

  RunFolder(RunFolder&&) noexcept;
  RunFolder& operator=(RunFolder&&) noexcept;
  ~RunFolder();

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path config_file() const { return dir_ / "config.toml"; }
  std::filesystem::path checkpoint_dir() const { return dir_ / "checkpoints"; }
  std::filesystem::path resume_file() const { return dir_ / "resume.ckpt"; }
  std::filesystem::path checkpoint_file(int64_t episode) const;

  // The checkpoint to resume from: resume.ckpt if it reads, else the newest periodic one that
  // does; nullopt if there is none. Unreadable files are reported through `warn`.
  std::optional<std::filesystem::path> latest_checkpoint(std::string* warn = nullptr) const;

  // Appends one row and flushes it.
  void append_metrics(const EpisodeRecord& r);
  // Keeps the header and the first `episodes` rows (atomically), then appends after them.
  // Throws: IoError if metrics.csv holds fewer complete rows than that.
  void truncate_metrics(int64_t episodes);

  // Sets train.episodes in the run's config.toml (atomically): a run ended early by its time
  // budget then reads as the run of that many episodes. Throws: IoError, ConfigError.
  void set_episodes(int64_t episodes) const;

  // Writes a trainer checkpoint as checkpoints/ckpt_<episode>.ckpt (periodic) and resume.ckpt.
  void write_checkpoint(const Trainer& trainer, bool periodic);
  // The same for a checkpoint's bytes after `episodes` episodes (parallel runs).
  void write_checkpoint(const std::string& bytes, int64_t episodes, bool periodic);

 private:
  explicit RunFolder(std::filesystem::path dir);
  void open_metrics();

  std::filesystem::path dir_;
  std::FILE* metrics_ = nullptr;
};

}  // namespace rampmerge::training
