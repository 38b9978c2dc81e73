#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <iostream>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "env/runner.hpp"
#include "env/simulation.hpp"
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

// The config with --seed, and training's scenario draws restricted to the --traffic-policy.
config::Config simulate_config(const SimulateArgs& a) {
  config::Config cfg = load(a.config, a.seed);
  using config::TrafficPolicy;
  if (a.traffic_policy == "constant") {
    cfg.sampling.traffic_policies = {TrafficPolicy::kConstant};
  } else if (a.traffic_policy == "random") {
    cfg.sampling.traffic_policies = {TrafficPolicy::kRandom};
  } else if (a.traffic_policy == "sumo") {
    cfg.sampling.traffic_policies = {TrafficPolicy::kSumo};
  } else {  // mixed: each vehicle draws one of the rule-based policies
    cfg.sampling.traffic_policies = {TrafficPolicy::kConstant, TrafficPolicy::kRandom};
  }
  return cfg;
}

void print_tally(const SimulateArgs& a, const config::Config& cfg, const std::string& network,
                 const env::SimulationTally& t, double wall) {
  using reward::Outcome;
  const double rate = wall > 0 ? double(t.steps) / wall : 0.0;
  if (a.json) {
    const nlohmann::json j = {{"command", "simulate"},
                              {"scene", config::to_string(cfg.scene.kind)},
                              {"network", network},
                              {"ego_policy", a.ego_policy},
                              {"traffic_policy", a.traffic_policy},
                              {"seed", cfg.seed},
                              {"episodes", t.episodes},
                              {"success", t.count(Outcome::kSuccess)},
                              {"collision", t.count(Outcome::kCollision)},
                              {"traffic_collision", t.count(Outcome::kTrafficCollision)},
                              {"stall", t.count(Outcome::kStall)},
                              {"steps", t.steps},
                              {"mean_ego_return", t.mean_ego_return()},
                              {"wall_s", wall},
                              {"steps_per_s", rate}};
    std::cout << j.dump() << std::endl;
    return;
  }
  std::printf("%lld episodes, %lld steps in %.2f s (%.0f steps/s)\n",
              static_cast<long long>(t.episodes), static_cast<long long>(t.steps), wall, rate);
  for (Outcome o :
       {Outcome::kSuccess, Outcome::kCollision, Outcome::kTrafficCollision, Outcome::kStall}) {
    std::printf("  %-18s %lld\n", std::string(reward::to_string(o)).c_str(),
                static_cast<long long>(t.count(o)));
  }
}

int run_simulate(const SimulateArgs& a) {
  const config::Config cfg = simulate_config(a);
  const Limits& lim = cfg.scene.limits;
  auto ego = policy::make_fixed_ego_policy(a.ego_policy, lim);
  auto constant = policy::make_traffic_policy(config::TrafficPolicy::kConstant, lim);
  auto random = policy::make_traffic_policy(config::TrafficPolicy::kRandom, lim);
  const env::Controllers controllers{ego.get(), {constant.get(), random.get(), nullptr}};

  World world = make_world(cfg);
  spdlog::info("simulate: {} episodes of {} on '{}', ego {}, traffic {}, seed {}", a.episodes,
               config::to_string(cfg.scene.kind), world.geometry.name, a.ego_policy,
               a.traffic_policy, cfg.seed);
  std::optional<replay::CaptureObserver> capture;
  if (!a.capture.empty()) {
    capture.emplace(replay::CaptureOptions{.dir = a.capture,
                                           .keep = replay::Keep::kAll,
                                           .source = "simulate",
                                           .fcd = !a.no_fcd,
                                           .rampmerge_bin = {}},
                    *world.env);
  }
  Progress progress("simulate", a.episodes, cfg.train.progress_interval_s);
  const auto tally = env::simulate(
      *world.env, cfg, controllers, a.episodes,
      [&](int64_t i, uint64_t seed) -> env::StepObserver* {
        if (!capture) return nullptr;
        capture->next_episode(replay::run_capture_name("simulate", i), seed);
        return &*capture;
      },
      [&](const env::SimulationTally& t) {
        using reward::Outcome;
        progress.update(t.episodes,
                        fmt::format("success {} collision {} stall {}", t.count(Outcome::kSuccess),
                                    t.count(Outcome::kCollision), t.count(Outcome::kStall)));
      });
  progress.finish();
  if (capture) {
    const int fcd = capture->finish();
    spdlog::info("captured {} episodes into '{}'", capture->written(), a.capture);
    if (fcd != 0)
      throw CaptureError("the FCD helper failed for some captures in '" + a.capture +
                         "' (see above)");
  }
  print_tally(a, cfg, world.geometry.name, tally, progress.elapsed_s());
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
  cmd->add_option("--episodes", a->episodes, "Number of episodes")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--seed", a->seed, "Override the config's seed");
  cmd->add_option("--ego-policy", a->ego_policy, "Ego policy")
      ->check(CLI::IsMember({"constant", "random", "accel", "brake"}));
  cmd->add_option("--traffic-policy", a->traffic_policy,
                  "Traffic policy; mixed: each vehicle draws constant or random; sumo: SUMO's "
                  "own drivers (traffic.sumo_car_follow_model)")
      ->check(CLI::IsMember({"constant", "random", "sumo", "mixed"}));
  cmd->add_flag("--json", a->json, "Print one JSON object on stdout instead of the summary");
  cmd->add_option("--capture", a->capture,
                  "Capture every episode into this folder (see rampmerge replay)");
  cmd->add_flag("--no-fcd", a->no_fcd,
                "With --capture: skip SUMO's FCD output beside each capture");
  cmd->callback([&run, a] { run = [a] { return run_simulate(*a); }; });
}

}  // namespace rampmerge::app
