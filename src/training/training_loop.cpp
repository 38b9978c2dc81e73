#include "training/training_loop.hpp"

#include <spdlog/spdlog.h>

#include <fmt/format.h>

#include <csignal>
#include <cstdio>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "training/parallel_loop.hpp"
#include "training/stop_signals.hpp"

namespace rampmerge::training {

namespace fs = std::filesystem;

namespace {

// Set by SIGINT/SIGTERM while a StopSignals lives: the one mutable global of the training stage,
// as a signal handler can reach nothing else.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

}  // namespace

StopSignals::StopSignals()
    : int_(std::signal(SIGINT, on_stop_signal)), term_(std::signal(SIGTERM, on_stop_signal)) {
  g_stop_signal = 0;
}

StopSignals::~StopSignals() {
  std::signal(SIGINT, int_);
  std::signal(SIGTERM, term_);
}

bool StopSignals::raised() const { return g_stop_signal != 0; }

config::Config resolve_config(const TrainRequest& r) {
  config::Config cfg;
  auto overrides = [&](config::Config& c) {
    if (r.seed) c.seed = *r.seed;
    if (r.checkpoint_every) c.train.checkpoint_every = *r.checkpoint_every;
  };
  if (r.resume) {
    const auto run = RunFolder::open(r.out);
    cfg = config::load_config(run.config_file());
    if (r.config) {
      config::Config given = config::load_config(*r.config);
      overrides(given);
      if (Trainer::resume_key(given) != Trainer::resume_key(cfg)) {
        throw ConfigError(r.config->string() + ": differs from the run's config '" +
                          run.config_file().string() +
                          "' (only train.episodes may change on resume)");
      }
    }
  } else {
    if (!r.config) throw ConfigError("train: --config FILE is required (unless --resume)");
    cfg = config::load_config(*r.config);
    overrides(cfg);
  }
  if (r.episodes) cfg.train.episodes = *r.episodes;
  // bad hyperparameters are refused before SUMO starts
  agent::validate(ddpg_config(cfg.learner, cfg.scene.limits));
  return cfg;
}

RunFolder open_run(const TrainRequest& r, const config::Config& config,
                   const std::string& sumo_version) {
  return r.resume ? RunFolder::open(r.out) : RunFolder::create(r.out, config, sumo_version);
}

void resume_from_latest(Trainer& trainer, RunFolder& run) {
  std::string warn;
  const auto ckpt = run.latest_checkpoint(&warn);
  if (!warn.empty()) spdlog::warn("skipped unreadable checkpoints: {}", warn);
  if (ckpt) {
    const auto file = agent::CheckpointFile::read(*ckpt);
    if (file.has_section(kParallelSection)) {
      throw CheckpointError(file.source() +
                            ": written by a parallel run; resume it under mpirun with the "
                            "same number of ranks");
    }
    trainer.load(file);
    spdlog::info("resuming '{}' from {} after episode {}", run.dir().string(),
                 ckpt->filename().string(), trainer.episodes_done());
  } else {
    spdlog::info("resuming '{}': no checkpoint yet, starting from episode 0", run.dir().string());
  }
  run.truncate_metrics(trainer.episodes_done());
}

std::optional<TimeBudget> read_time_budget(const RunFolder& run) {
  const fs::path file = run.dir() / "time_budget.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  const std::string text = read_file(file);
  TimeBudget b;
  if (std::sscanf(text.c_str(), "{\"minutes\": %lf, \"spent_s\": %lf}", &b.minutes, &b.spent_s) !=
          2 ||
      !(b.minutes > 0.0) || !(b.spent_s >= 0.0)) {
    throw IoError("'" + file.string() +
                  "': not a time budget (expected {\"minutes\": M, \"spent_s\": S}, M > 0)");
  }
  return b;
}

void write_time_budget(const RunFolder& run, const TimeBudget& b) {
  write_file_atomic(
      run.dir() / "time_budget.json",
      fmt::format("{{\"minutes\": {}, \"spent_s\": {:.3f}}}\n", b.minutes, b.spent_s));
}

namespace {

// One trainer step. A SUMO failure drops the episode it broke, writes resume.ckpt of the last
// complete one and names both.
bool step_naming_episode(Trainer& trainer, RunFolder& run) {
  try {
    return trainer.step();
  } catch (const SumoError& e) {
    const int64_t done = trainer.episodes_done();
    std::string what = "training episode " + std::to_string(done + 1) + ": " + e.what();
    trainer.abandon_episode();
    try {
      run.write_checkpoint(trainer, false);
    } catch (const Error& w) {
      throw SumoError(what + "; writing resume.ckpt of episode " + std::to_string(done) +
                      " failed too: " + w.what());
    }
    throw SumoError(what + " (resume.ckpt holds the run after episode " + std::to_string(done) +
                    "; --resume continues from there)");
  }
}

}  // namespace

LoopEnd train_loop(Trainer& trainer, RunFolder& run, const config::TrainConfig& train,
                   const LoopHooks& hooks) {
  const StopSignals stop;
  trainer.keep_episode_start();
  while (!step_naming_episode(trainer, run)) {
    if (!trainer.episode_finished()) continue;
    const EpisodeRecord& r = trainer.last_episode();
    run.append_metrics(r);
    if (hooks.on_episode) hooks.on_episode(r);
    const int64_t done = trainer.episodes_done();
    if (done < trainer.episodes_total() && hooks.out_of_time && hooks.out_of_time()) {
      trainer.set_episodes_total(done);
      run.set_episodes(done);
      spdlog::info("time budget spent after episode {}: the run ends here (as --episodes {})", done,
                   done);
    }
    // checkpoint cadence: every checkpoint_every episodes and after the last
    const bool periodic = done % train.checkpoint_every == 0 || done == trainer.episodes_total();
    if (periodic) {
      run.write_checkpoint(trainer, true);
      if (hooks.on_checkpoint) hooks.on_checkpoint(run.checkpoint_file(done));
    }
    if (stop.raised()) {
      if (!periodic) run.write_checkpoint(trainer, false);
      spdlog::info("interrupted after episode {}: checkpoint written; continue with --resume",
                   done);
      return LoopEnd::kInterrupted;
    }
  }
  return LoopEnd::kDone;
}

}  // namespace rampmerge::training
