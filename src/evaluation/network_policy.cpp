#include "evaluation/network_policy.hpp"

#include <system_error>

#include "agent/checkpoint.hpp"
#include "agent/ddpg_agent.hpp"
#include "agent/state_record.hpp"
#include "core/error.hpp"
#include "observation/observation.hpp"

namespace rampmerge::evaluation {

std::unique_ptr<policy::Policy> load_network_policy(const std::filesystem::path& checkpoint,
                                                    Network which, const config::Config& config) {
  std::error_code ec;
  const auto status = std::filesystem::status(checkpoint, ec);
  if (ec || !std::filesystem::exists(status)) {
    throw CheckpointError("checkpoint '" + checkpoint.string() + "': no such file");
  }
  if (!std::filesystem::is_regular_file(status)) {
    throw CheckpointError("checkpoint '" + checkpoint.string() + "': not a regular file");
  }
  // the trainer's layout: one section per network (training/trainer.cpp)
  const bool merge = which == Network::kMerge;
  const auto file = agent::CheckpointFile::read(checkpoint);
  auto section = file.section(merge ? "merge_agent" : "traffic_agent");
  auto net = std::make_shared<const agent::DdpgAgent>(agent::DdpgAgent::restore(section));
  // the previous action in its state (docs/model.md §5, "Variants"): as it was trained, or refused
  const std::string_view name = merge ? "merge" : "traffic";
  const auto trained = agent::read_state_record(file);
  const bool with = config::includes(trained, merge);
  if (with != config.observation.previous_action(merge)) {
    throw CheckpointError(
        "checkpoint '" + checkpoint.string() + "': its " + std::string(name) +
        " network was trained " + (with ? "with" : "without") +
        " the previous action in its state (observation.include_previous_action = \"" +
        std::string(config::to_string(trained)) + "\"), but the config's \"" +
        std::string(config::to_string(config.observation.include_previous_action)) + "\" " +
        (with ? "leaves it out" : "adds it") +
        "; use the observation.include_previous_action of the run's config.toml");
  }
  const int want = merge ? observation::merge_size(config) : observation::traffic_size(config);
  if (net->state_dim() != want) {
    throw CheckpointError("checkpoint '" + checkpoint.string() + "': its " + std::string(name) +
                          " network takes " + std::to_string(net->state_dim()) + " inputs, but a " +
                          std::string(config::to_string(config.scene.kind)) + " " +
                          std::string(name) + " state has " + std::to_string(want) +
                          " (a checkpoint of another scene?)");
  }
  return std::make_unique<ActorPolicy>(
      checkpoint.filename().string() + (merge ? ":merge" : ":traffic"),
      [net](std::span<const float> s) { return net->act(s); });
}

}  // namespace rampmerge::evaluation
