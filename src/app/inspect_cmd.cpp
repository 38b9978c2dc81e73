#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "agent/checkpoint.hpp"
#include "agent/ddpg_agent.hpp"
#include "agent/inspect.hpp"
#include "app/commands.hpp"

namespace rampmerge::app {

namespace {

struct InspectArgs {
  std::string checkpoint;
  std::string network = "both";
  bool json = false;
};

nlohmann::json to_json(const agent::Inspection& i, int inputs) {
  return {{"inputs", inputs},
          {"transitions", i.transitions},
          {"demonstrations", i.demonstrations},
          {"updates", i.updates},
          {"sigma_mps2", i.sigma_mps2},
          {"coast_share", i.coast_share},
          {"demo_coast_share", i.demo_coast_share},
          {"mean_abs_action_mps2", i.mean_abs_action_mps2},
          {"demo_mean_abs_action_mps2", i.demo_mean_abs_action_mps2},
          {"mean_actor_gap_u", i.mean_actor_gap_u},
          {"demo_mean_actor_gap_u", i.demo_mean_actor_gap_u},
          {"q_filter_pass", i.q_filter_pass},
          {"return_filter_pass", i.return_filter_pass},
          {"actor_at_min_share", i.actor_at_min_share},
          {"actor_at_max_share", i.actor_at_max_share},
          {"mean_abs_dq_du", i.mean_abs_dq_du},
          {"median_abs_dq_du", i.median_abs_dq_du}};
}

void print(const std::string& name, const agent::Inspection& i, int inputs,
           const agent::InspectOptions& o) {
  const double pct = 100.0;
  std::printf(
      "%s network (%d inputs): %lld transitions in the replay, %lld demonstrations (%.1f %%), "
      "%llu updates, sigma %.4g m/s^2\n",
      name.c_str(), inputs, static_cast<long long>(i.transitions),
      static_cast<long long>(i.demonstrations),
      i.transitions > 0 ? pct * double(i.demonstrations) / double(i.transitions) : 0.0,
      static_cast<unsigned long long>(i.updates), i.sigma_mps2);
  std::printf("  stored actions: %.1f %% coast (|a| <= %g m/s^2), mean |a| %.3f m/s^2",
              pct * i.coast_share, o.coast_mps2, i.mean_abs_action_mps2);
  if (i.demonstrations > 0) {
    std::printf("; demonstrations: %.1f %% coast, mean |a| %.3f m/s^2", pct * i.demo_coast_share,
                i.demo_mean_abs_action_mps2);
  }
  std::printf("\n  actor against the stored actions: mean |u(mu(s)) - u(a)| %.3f tanh units",
              i.mean_actor_gap_u);
  if (i.demonstrations > 0) std::printf(" (demonstrations %.3f)", i.demo_mean_actor_gap_u);
  std::printf("\n");
  if (i.demonstrations > 0) {
    std::printf(
        "  behaviour cloning's filters over the demonstrations: q passes %.1f %%, return "
        "passes %.1f %%\n",
        pct * i.q_filter_pass, pct * i.return_filter_pass);
  }
  std::printf(
      "  actor at an action limit (|u| >= %g) in the replay's states: a_min %.1f %%, a_max "
      "%.1f %%\n",
      o.limit_u, pct * i.actor_at_min_share, pct * i.actor_at_max_share);
  std::printf(
      "  critic's pull |dQ/du| at mu(s): mean %.4g, median %.4g (scaled reward per tanh unit)\n",
      i.mean_abs_dq_du, i.median_abs_dq_du);
}

int run_inspect(const InspectArgs& a) {
  const auto file = agent::CheckpointFile::read(a.checkpoint);
  const agent::InspectOptions options;
  std::vector<std::string> networks;
  if (a.network != "traffic") networks.push_back("merge");
  if (a.network != "merge") networks.push_back("traffic");
  nlohmann::json j = {{"command", "inspect"}, {"checkpoint", a.checkpoint}};
  for (const auto& name : networks) {
    // the trainer's layout: one section per network (training/trainer.cpp)
    auto section = file.section(name + "_agent");
    auto net = agent::DdpgAgent::restore(section);
    const auto i = agent::inspect(net, options);
    if (a.json) {
      j["networks"][name] = to_json(i, net.state_dim());
    } else {
      print(name, i, net.state_dim(), options);
    }
  }
  if (a.json) std::cout << j.dump() << std::endl;
  return 0;
}

}  // namespace

void add_inspect(CLI::App& app, std::function<int()>& run) {
  auto a = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "What a checkpoint's replay says about its learning: the stored actions (explored and "
      "demonstrated), the actor's distance to them, how often behaviour cloning's filters pass, "
      "the critic's pull on the actor and whether the actor sits at an action limit "
      "(docs/training.md)");
  cmd->add_option("checkpoint", a->checkpoint,
                  "A training checkpoint (ckpt_*.ckpt, best.ckpt, resume.ckpt)")
      ->required();
  cmd->add_option("--network", a->network, "Which network's replay")
      ->check(CLI::IsMember({"merge", "traffic", "both"}))
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "Print one JSON object on stdout instead of the summary");
  cmd->callback([&run, a] { run = [a] { return run_inspect(*a); }; });
}

}  // namespace rampmerge::app
