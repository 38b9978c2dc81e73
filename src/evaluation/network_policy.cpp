#include "evaluation/network_policy.hpp"

#include <system_error>

#include "core/error.hpp"

namespace rampmerge::evaluation {

std::unique_ptr<policy::Policy> load_network_policy(const std::filesystem::path& checkpoint, Network which,
                                                    const config::Config& config) {
  std::error_code ec;
  const auto status = std::filesystem::status(checkpoint, ec);
  if (ec || !std::filesystem::exists(status)) {
    throw CheckpointError("checkpoint '" + checkpoint.string() + "': no such file");
  }
  if (!std::filesystem::is_regular_file(status)) {
    throw CheckpointError("checkpoint '" + checkpoint.string() + "': not a regular file");
  }
  // TODO(agent): the one change once the trainer's checkpoint layout is fixed: read the file,
  // build the agent for the network's state size and config.learner, load its section:
  //   auto agent = std::make_shared<agent::DdpgAgent>(state_dim(config, which), ...);
  //   agent->load(agent::CheckpointFile::read(checkpoint).section(section_name(which)));
  //   return std::make_unique<ActorPolicy>(checkpoint.filename().string(),
  //                                        [agent](std::span<const float> s) { return agent->act(s); });
  // (and rampmerge_agent in this module's DEPS)
  (void)config;
  throw CheckpointError("checkpoint '" + checkpoint.string() + "': reading the " +
                        (which == Network::kMerge ? "merge" : "traffic") +
                        " network of a checkpoint is not wired into the standard test yet "
                        "(it waits for the DDPG learner, src/agent)");
}

}  // namespace rampmerge::evaluation
