#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <array>
#include <cstdio>
#include <iostream>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "env/runner.hpp"
#include "policy/policy.hpp"
#include "replay/capture_observer.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::app {

namespace {

struct SimulateArgs {
  std::string config;
  int64_t episodes = 100;
  std::optional<uint64_t> seed;
  std::string ego_policy = "constant";
  std::string traffic_policy = "mixed";
  bool json = false;
  std::string capture;
  bool no_fcd = false;
};

int run_simulate(const SimulateArgs& a) {
  config::Config cfg = load(a.config, a.seed);
  const Limits& lim = cfg.scene.limits;

  // traffic: one fixed policy, or each vehicle drawing from the rule-based ones
  using config::TrafficPolicy;
  if (a.traffic_policy == "constant") {
    cfg.sampling.traffic_policies = {TrafficPolicy::kConstant};
  } else if (a.traffic_policy == "random") {
    cfg.sampling.traffic_policies = {TrafficPolicy::kRandom};
  } else {
    cfg.sampling.traffic_policies = {TrafficPolicy::kConstant, TrafficPolicy::kRandom};
  }
  auto ego = policy::make_fixed_ego_policy(a.ego_policy, lim);
  auto constant = policy::make_traffic_policy(TrafficPolicy::kConstant, lim);
  auto random = policy::make_traffic_policy(TrafficPolicy::kRandom, lim);
  env::Controllers controllers;
  controllers.merge = ego.get();
  controllers.traffic = {constant.get(), random.get(), nullptr};

  World world = make_world(cfg);
  spdlog::info("simulate: {} episodes of {} on '{}', ego {}, traffic {}, seed {}", a.episodes,
               config::to_string(cfg.scene.kind), world.geometry.name, a.ego_policy,
               a.traffic_policy, cfg.seed);

  std::array<int64_t, 5> counts{};
  int64_t steps = 0;
  double ego_return = 0.0;
  std::optional<replay::CaptureObserver> capture;
  if (!a.capture.empty()) {
    capture.emplace(replay::CaptureOptions{.dir = a.capture, .keep = replay::Keep::kAll, .source = "simulate",
                                           .fcd = !a.no_fcd, .rampmerge_bin = {}},
                    *world.env);
  }
  env::EpisodeRunner runner;
  Progress progress("simulate", a.episodes, cfg.train.progress_interval_s);
  for (int64_t i = 0; i < a.episodes; ++i) {
    Rng draw(derive_seed(cfg.seed, "simulate/scenario", uint64_t(i)));
    const auto scenario = scenario::sample_training_scenario(cfg, draw);
    const uint64_t seed = derive_seed(cfg.seed, "simulate/episode", uint64_t(i));
    if (capture) capture->next_episode(replay::run_capture_name("simulate", i), seed);
    const auto st = runner.run(*world.env, scenario, seed, controllers, capture ? &*capture : nullptr);
    ++counts[static_cast<size_t>(st.outcome)];
    steps += st.steps;
    ego_return += st.ego_return;
    char status[128];
    std::snprintf(status, sizeof status, "success %lld collision %lld stall %lld",
                  static_cast<long long>(counts[1]), static_cast<long long>(counts[2]),
                  static_cast<long long>(counts[4]));
    progress.update(i + 1, status);
  }
  progress.finish();
  const double wall = progress.elapsed_s();
  if (capture) {
    const int fcd = capture->finish();
    spdlog::info("captured {} episodes into '{}'", capture->written(), a.capture);
    if (fcd != 0) throw CaptureError("the FCD helper failed for some captures in '" + a.capture + "' (see above)");
  }

  using reward::Outcome;
  auto n = [&](Outcome o) { return counts[static_cast<size_t>(o)]; };
  if (a.json) {
    nlohmann::json j = {
        {"command", "simulate"},
        {"scene", config::to_string(cfg.scene.kind)},
        {"network", world.geometry.name},
        {"ego_policy", a.ego_policy},
        {"traffic_policy", a.traffic_policy},
        {"seed", cfg.seed},
        {"episodes", a.episodes},
        {"success", n(Outcome::kSuccess)},
        {"collision", n(Outcome::kCollision)},
        {"traffic_collision", n(Outcome::kTrafficCollision)},
        {"stall", n(Outcome::kStall)},
        {"steps", steps},
        {"mean_ego_return", a.episodes ? ego_return / double(a.episodes) : 0.0},
        {"wall_s", wall},
        {"steps_per_s", wall > 0 ? double(steps) / wall : 0.0},
    };
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("%lld episodes, %lld steps in %.2f s (%.0f steps/s)\n", static_cast<long long>(a.episodes),
                static_cast<long long>(steps), wall, wall > 0 ? double(steps) / wall : 0.0);
    std::printf("  success            %lld\n", static_cast<long long>(n(Outcome::kSuccess)));
    std::printf("  collision          %lld\n", static_cast<long long>(n(Outcome::kCollision)));
    std::printf("  traffic_collision  %lld\n", static_cast<long long>(n(Outcome::kTrafficCollision)));
    std::printf("  stall              %lld\n", static_cast<long long>(n(Outcome::kStall)));
  }
  return 0;
}

}  // namespace

void add_simulate(CLI::App& app, std::function<int()>& run) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Run episodes with fixed policies on scenarios sampled as in training");
  cmd->add_option("--config", a->config, "Config file (TOML), e.g. configs/three_vehicle.toml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--episodes", a->episodes, "Number of episodes")->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--seed", a->seed, "Override the config's seed");
  cmd->add_option("--ego-policy", a->ego_policy, "Ego policy")
      ->check(CLI::IsMember({"constant", "random", "accel", "brake"}));
  cmd->add_option("--traffic-policy", a->traffic_policy,
                  "Traffic policy; mixed: each vehicle draws constant or random")
      ->check(CLI::IsMember({"constant", "random", "mixed"}));
  cmd->add_flag("--json", a->json, "Print one JSON object on stdout instead of the summary");
  cmd->add_option("--capture", a->capture, "Capture every episode into this folder (see rampmerge replay)");
  cmd->add_flag("--no-fcd", a->no_fcd, "With --capture: skip SUMO's FCD output beside each capture");
  cmd->callback([&run, a] { run = [a] { return run_simulate(*a); }; });
}

}  // namespace rampmerge::app
