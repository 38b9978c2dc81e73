#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <deque>
#include <filesystem>
#include <optional>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/error.hpp"
#include "dist/ranks.hpp"
#include "evaluation/workers.hpp"
#include "replay/capture_observer.hpp"
#include "training/parallel_loop.hpp"
#include "training/run_folder.hpp"
#include "training/trainer.hpp"
#include "training/training_loop.hpp"

namespace rampmerge::app {

namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  training::TrainRequest request;
  std::string config;
  std::string capture;
  bool no_fcd = false;
  int round_steps = training::ParallelOptions{}.round_steps;
};

// Moving statistics over the last `n` episodes, for the progress line.
class Recent {
 public:
  explicit Recent(size_t n) : n_(n) {}
  void add(double ret, bool collision) {
    q_.push_back({ret, collision});
    sum_ += ret;
    hits_ += collision;
    if (q_.size() > n_) {
      sum_ -= q_.front().first;
      hits_ -= q_.front().second;
      q_.pop_front();
    }
  }
  double mean() const { return q_.empty() ? 0.0 : sum_ / double(q_.size()); }
  double collision_rate() const { return q_.empty() ? 0.0 : double(hits_) / double(q_.size()); }

 private:
  size_t n_;
  std::deque<std::pair<double, bool>> q_;
  double sum_ = 0.0;
  int hits_ = 0;
};

// One captured episode every train.capture_every, into `dir`. Throws: ConfigError.
std::unique_ptr<replay::CaptureObserver> arm_capture(const TrainArgs& a, const config::Config& cfg,
                                                     training::Trainer& trainer,
                                                     env::MergeEnv& env) {
  if (a.capture.empty()) return nullptr;
  if (cfg.train.capture_every <= 0) {
    throw ConfigError(
        "train --capture: set train.capture_every (episodes between captures) in the config");
  }
  auto capture =
      std::make_unique<replay::CaptureObserver>(replay::CaptureOptions{.dir = a.capture,
                                                                       .keep = replay::Keep::kAll,
                                                                       .source = "train",
                                                                       .fcd = !a.no_fcd,
                                                                       .rampmerge_bin = {}},
                                                env);
  trainer.set_episode_hook([c = capture.get(), every = cfg.train.capture_every](
                               int64_t e, uint64_t seed) -> env::StepObserver* {
    if (!replay::capture_due(e, every)) return nullptr;
    c->next_episode(replay::run_capture_name("train", e), seed);
    return c;
  });
  return capture;
}

int run_train(TrainArgs a, const dist::Ranks& ranks) {
  if (!a.config.empty()) a.request.config = a.config;
  const config::Config cfg = training::resolve_config(a.request);
  const bool parallel = ranks.size() > 1;
  if (parallel && !a.capture.empty())
    throw ConfigError("train --capture: not under mpirun (capture from a single-process run)");
  if (parallel && a.request.minutes) {
    throw ConfigError(
        "train --minutes: not under mpirun (a budget is per process; give --episodes, or run "
        "the jobs of `rampmerge sweep --minutes` under mpirun)");
  }
  // rank 0 owns the run folder; the others learn whether it could open it
  std::optional<training::RunFolder> run;
  std::string error;
  if (ranks.root()) {
    try {
      run.emplace(training::open_run(a.request, cfg, sumo::SumoSession::version()));
    } catch (const Error& e) {
      if (!parallel) throw;
      error = e.what();
    }
  }
  if (parallel) {
    error = ranks.broadcast(error);
    if (!error.empty()) {
      if (ranks.root()) throw IoError(error);
      return 1;
    }
  }
  // the checkpoint scorer works beside training, on the other core, in a process of its own with
  // its own SUMO (`rampmerge select --follow`): it scores each periodic checkpoint as its name
  // arrives, keeps selection.csv and best.ckpt, and at the end runs the finalists
  std::unique_ptr<evaluation::BackgroundWorker> scorer;
  if (cfg.train.eval_grid_fraction > 0.0 && ranks.root()) {
    scorer = std::make_unique<evaluation::BackgroundWorker>(
        std::vector<std::string>{"select", run->dir().string(), "--follow", "--jobs",
                                 std::to_string(host_cores())},
        "checkpoint scorer");
  }
  World world = make_world(cfg);
  training::Trainer trainer(cfg, *world.env);
  if (a.request.resume && !parallel) training::resume_from_latest(trainer, *run);
  trainer.set_episodes_total(cfg.train.episodes);
  const auto capture = arm_capture(a, cfg, trainer, *world.env);
  spdlog::info(
      "train: {} episodes of {} on '{}', seed {}, checkpoint every {}, into '{}'{}",
      cfg.train.episodes, config::to_string(cfg.scene.kind), world.geometry.name, cfg.seed,
      cfg.train.checkpoint_every, run ? run->dir().string() : a.request.out.string(),
      parallel ? fmt::format(" ({} ranks, rounds of {} steps each)", ranks.size(), a.round_steps)
               : "");

  // a time budget: --minutes sets it (on resume: replaces it), else the run's own, if any
  std::optional<training::TimeBudget> budget;
  if (run && !parallel) {
    budget = training::read_time_budget(*run);
    if (a.request.minutes) {
      budget = training::TimeBudget{*a.request.minutes, budget ? budget->spent_s : 0.0};
      training::write_time_budget(*run, *budget);
    }
    if (budget) {
      spdlog::info("train: time budget {} min, {:.1f} s spent before this call", budget->minutes,
                   budget->spent_s);
    }
  }
  int64_t start = trainer.episodes_done(), done = start, steps = 0;
  Progress progress("train", cfg.train.episodes, cfg.train.progress_interval_s, start);
  auto spent_s = [&] { return (budget ? budget->spent_s : 0.0) + progress.elapsed_s(); };
  Recent recent(1000);
  const training::LoopHooks hooks{
      .on_episode =
          [&](const training::EpisodeRecord& r) {
            done = r.episode;
            steps = r.global_step;
            recent.add(r.ego_return, r.outcome == reward::Outcome::kCollision);
            progress.update(
                done, fmt::format("| return (last 1000) {:.4g} | collisions {:.1f}% | sigma {:.3g}",
                                  recent.mean(), 100.0 * recent.collision_rate(), r.sigma));
          },
      .on_checkpoint =
          [&](const fs::path& c) {
            if (budget) training::write_time_budget(*run, {budget->minutes, spent_s()});
            if (scorer) scorer->send(c.filename().string());
          },
      .out_of_time = [&] { return budget && spent_s() >= 60.0 * budget->minutes; }};
  training::LoopEnd end;
  if (parallel) {
    end =
        training::train_parallel(trainer, run ? &*run : nullptr, cfg, ranks,
                                 {.round_steps = a.round_steps, .resume = a.request.resume}, hooks);
  } else {
    end = training::train_loop(trainer, *run, cfg.train, hooks);
    done = trainer.episodes_done();
    steps = trainer.global_steps();
  }
  if (!ranks.root()) return end == training::LoopEnd::kInterrupted ? 130 : 0;
  progress.finish();
  if (end == training::LoopEnd::kInterrupted) return 130;
  if (capture && capture->finish() != 0) {
    throw CaptureError("the FCD helper failed for some captures in '" + a.capture +
                       "' (see above)");
  }
  spdlog::info("trained {} episodes ({} env steps{}) in {:.3f} s; run folder '{}'", done - start,
               steps, parallel ? " over all ranks" : "", progress.elapsed_s(), run->dir().string());
  if (!scorer) return 0;
  spdlog::info("train: waiting for the checkpoint scorer{}",
               cfg.train.finalists > 0 ? " and the finalists" : "");
  world.close();  // both cores for the finalists
  scorer->finish();
  spdlog::info("best controller: '{}'", (run->dir() / "best.ckpt").string());
  return 0;
}

}  // namespace

void add_train(CLI::App& app, std::function<int()>& run, const dist::Ranks& ranks) {
  auto a = std::make_shared<TrainArgs>();
  auto& r = a->request;
  CLI::App* cmd = app.add_subcommand(
      "train", "Multi-agent DDPG self-play: train the merge and traffic networks");
  cmd->add_option("--config", a->config,
                  "Config file (TOML); with --resume, defaults to the run's config.toml");
  cmd->add_option("--out", r.out, "Run folder (created; with --resume, continued)")->required();
  cmd->add_option("--episodes", r.episodes, "Total episodes (overrides train.episodes)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--checkpoint-every", r.checkpoint_every,
                  "Checkpoint period in episodes (train.checkpoint_every)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--seed", r.seed, "Override the config's seed");
  cmd->add_flag("--resume", r.resume, "Continue the run in --out from its last checkpoint");
  cmd->add_option("--minutes", r.minutes,
                  "Wall-time budget for training: the run ends after the episode in progress once "
                  "it is spent, as if --episodes had been that episode (kept across --resume; "
                  "docs/training.md)")
      ->check(CLI::Range(1e-6, 1e7));
  cmd->add_option("--capture", a->capture,
                  "Capture one episode every train.capture_every into this folder");
  cmd->add_flag("--no-fcd", a->no_fcd,
                "With --capture: skip SUMO's FCD output beside each capture");
  cmd->add_option(
         "--round-steps", a->round_steps,
         "Under mpirun: env steps per rank per round of parallel training, on average (the "
         "ranks with fewer updates to make take more; docs/training.md)")
      ->check(CLI::Range(1, 1000000));
  cmd->callback([&run, &ranks, a] { run = [a, &ranks] { return run_train(*a, ranks); }; });
}

}  // namespace rampmerge::app
