#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <optional>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/error.hpp"
#include "evaluation/workers.hpp"
#include "replay/capture_observer.hpp"
#include "training/run_folder.hpp"
#include "training/trainer.hpp"

namespace rampmerge::app {

namespace {

namespace fs = std::filesystem;

// Set by SIGINT/SIGTERM; the training loop finishes its episode, checkpoints and exits.
// The one mutable global of the app: a signal handler can reach nothing else.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

struct TrainArgs {
  std::string config;
  std::string out;
  std::optional<int64_t> episodes;
  std::optional<int64_t> checkpoint_every;
  std::optional<uint64_t> seed;
  bool resume = false;
  std::string capture;
  bool no_fcd = false;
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

int run_train(const TrainArgs& a) {
  const fs::path out = a.out;

  // the config: the run's own on resume, checked against --config if one is given
  config::Config cfg;
  if (a.resume) {
    const auto run = training::RunFolder::open(out);
    cfg = config::load_config(run.config_file());
    if (!a.config.empty()) {
      config::Config given = config::load_config(a.config);
      if (a.seed) given.seed = *a.seed;
      if (a.checkpoint_every) given.train.checkpoint_every = *a.checkpoint_every;
      if (training::Trainer::resume_key(given) != training::Trainer::resume_key(cfg)) {
        throw ConfigError(a.config + ": differs from the run's config '" + run.config_file().string() +
                          "' (only train.episodes may change on resume)");
      }
    }
  } else {
    if (a.config.empty()) throw ConfigError("train: --config FILE is required (unless --resume)");
    cfg = config::load_config(a.config);
    if (a.seed) cfg.seed = *a.seed;
    if (a.checkpoint_every) cfg.train.checkpoint_every = *a.checkpoint_every;
  }
  if (a.episodes) cfg.train.episodes = *a.episodes;

  // refuse bad hyperparameters before SUMO starts
  agent::validate(training::ddpg_config(cfg.learner, cfg.scene.limits));

  training::RunFolder run = a.resume ? training::RunFolder::open(out)
                                     : training::RunFolder::create(out, cfg, sumo::SumoSession::version());
  // the checkpoint scorer works beside training, on the other core, in a process of its own with
  // its own SUMO (`rampmerge select --follow`): it scores each periodic checkpoint as its name
  // arrives, keeps selection.csv and best.ckpt, and at the end runs the finalists
  std::unique_ptr<evaluation::BackgroundWorker> scorer;
  if (cfg.train.eval_grid_fraction > 0.0) {
    scorer = std::make_unique<evaluation::BackgroundWorker>(
        std::vector<std::string>{"select", out.string(), "--follow", "--jobs", std::to_string(host_cores())},
        "checkpoint scorer");
  }
  World world = make_world(cfg);
  training::Trainer trainer(cfg, *world.env);
  if (a.resume) {
    std::string warn;
    const auto ckpt = run.latest_checkpoint(&warn);
    if (!warn.empty()) spdlog::warn("skipped unreadable checkpoints: {}", warn);
    if (ckpt) {
      trainer.load(agent::CheckpointFile::read(*ckpt));
      spdlog::info("resuming '{}' from {} after episode {}", out.string(), ckpt->filename().string(),
                   trainer.episodes_done());
    } else {
      spdlog::info("resuming '{}': no checkpoint yet, starting from episode 0", out.string());
    }
    run.truncate_metrics(trainer.episodes_done());
  }
  trainer.set_episodes_total(cfg.train.episodes);

  spdlog::info("train: {} episodes of {} on '{}', seed {}, checkpoint every {}, into '{}'", cfg.train.episodes,
               config::to_string(cfg.scene.kind), world.geometry.name, cfg.seed, cfg.train.checkpoint_every,
               out.string());

  // one captured episode every train.capture_every
  std::unique_ptr<replay::CaptureObserver> capture;
  if (!a.capture.empty()) {
    if (cfg.train.capture_every <= 0) {
      throw ConfigError("train --capture: set train.capture_every (episodes between captures) in the config");
    }
    capture = std::make_unique<replay::CaptureObserver>(
        replay::CaptureOptions{.dir = a.capture, .keep = replay::Keep::kAll, .source = "train", .fcd = !a.no_fcd,
                               .rampmerge_bin = {}},
        *world.env);
    trainer.set_episode_hook([&capture, every = cfg.train.capture_every](int64_t e, uint64_t seed) -> env::StepObserver* {
      if (!replay::capture_due(e, every)) return nullptr;
      capture->next_episode(replay::run_capture_name("train", e), seed);
      return capture.get();
    });
  }

  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  Progress progress("train", cfg.train.episodes, cfg.train.progress_interval_s);
  Recent recent(1000);
  const int64_t start = trainer.episodes_done();
  while (!trainer.step()) {
    if (!trainer.episode_finished()) continue;
    const auto& r = trainer.last_episode();
    run.append_metrics(r);
    recent.add(r.ego_return, r.outcome == reward::Outcome::kCollision);
    const int64_t done = trainer.episodes_done();
    const bool periodic = done % cfg.train.checkpoint_every == 0 || done == cfg.train.episodes;
    if (periodic) {
      run.write_checkpoint(trainer, true);
      if (scorer) scorer->send(run.checkpoint_file(done).filename().string());
    }
    if (g_stop_signal != 0) {
      progress.finish();
      if (!periodic) run.write_checkpoint(trainer, false);
      spdlog::info("interrupted after episode {}: checkpoint written; continue with --resume", done);
      return 130;
    }
    char status[160];
    std::snprintf(status, sizeof status, "| return (last 1000) %.4g | collisions %.1f%% | sigma %.3g", recent.mean(),
                  100.0 * recent.collision_rate(), r.sigma);
    progress.update(done - start, status);
  }
  progress.finish();
  const double wall = progress.elapsed_s();
  if (capture && capture->finish() != 0) {
    throw CaptureError("the FCD helper failed for some captures in '" + a.capture + "' (see above)");
  }
  spdlog::info("trained {} episodes ({} env steps) in {:.3f} s; run folder '{}'", trainer.episodes_done() - start,
               trainer.global_steps(), wall, out.string());
  if (scorer) {
    spdlog::info("train: waiting for the checkpoint scorer{}", cfg.train.finalists > 0 ? " and the finalists" : "");
    // both cores for the finalists: this process's SUMO closes first (env, bridge, session)
    world.env.reset();
    world.bridge.reset();
    world.session.reset();
    scorer->finish();
    spdlog::info("best controller: '{}' (see selection.csv{})", (out / "best.ckpt").string(),
                 cfg.train.finalists > 0 ? ", finalists.csv" : "");
  }
  return 0;
}

}  // namespace

void add_train(CLI::App& app, std::function<int()>& run) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "Multi-agent DDPG self-play: train the merge and traffic networks");
  cmd->add_option("--config", a->config, "Config file (TOML); with --resume, defaults to the run's config.toml");
  cmd->add_option("--out", a->out, "Run folder (created; with --resume, continued)")->required();
  cmd->add_option("--episodes", a->episodes, "Total episodes (overrides train.episodes)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--checkpoint-every", a->checkpoint_every, "Checkpoint period in episodes (train.checkpoint_every)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--seed", a->seed, "Override the config's seed");
  cmd->add_flag("--resume", a->resume, "Continue the run in --out from its last checkpoint");
  cmd->add_option("--capture", a->capture, "Capture one episode every train.capture_every into this folder");
  cmd->add_flag("--no-fcd", a->no_fcd, "With --capture: skip SUMO's FCD output beside each capture");
  cmd->callback([&run, a] { run = [a] { return run_train(*a); }; });
}

}  // namespace rampmerge::app
