#pragma once
// Test helper: a checkpoint holding an untrained traffic network, so that reactive traffic runs
// (its behaviour is arbitrary, which suits tests of what must hold against any traffic network).

#include <filesystem>
#include <string>

#include "agent/checkpoint.hpp"
#include "agent/ddpg_agent.hpp"
#include "config/config.hpp"
#include "observation/observation.hpp"
#include "scratch.hpp"
#include "training/trainer.hpp"

namespace rampmerge::testing {

// Writes it to the scratch folder `dir` and returns its path. Links rampmerge_training.
inline std::filesystem::path untrained_traffic_checkpoint(const config::Config& c,
                                                          const std::string& dir) {
  const auto path = scratch_path(dir, "traffic.ckpt");
  const agent::DdpgAgent net(observation::traffic_size(c.scene.kind),
                             training::ddpg_config(c.learner, c.scene.limits), 7);
  agent::BinaryWriter w;
  net.save(w);
  agent::CheckpointFile file;
  file.add_section("traffic_agent", std::move(w));
  file.write(path);
  return path;
}

}  // namespace rampmerge::testing
