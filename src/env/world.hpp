#pragma once

#include <memory>

#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "scenario/geometry.hpp"
#include "sumo/bridge.hpp"
#include "sumo/session.hpp"

namespace rampmerge::env {

// SUMO, the bridge and the environment for one config, in construction order. The environment
// refers to the config given to make_world: keep that alive as long as the world.
struct World {
  scenario::Geometry geometry;
  std::unique_ptr<sumo::SumoSession> session;
  std::unique_ptr<sumo::Bridge> bridge;
  std::unique_ptr<MergeEnv> env;

  // Closes SUMO now, in the reverse order of construction (as the destructor would), so that
  // worker processes can have both cores.
  void close() {
    env.reset();
    bridge.reset();
    session.reset();
  }
};

// Checks the network folder before SUMO starts, then starts SUMO with the network's own inputs
// (its route files) and the seed derive_seed(config.seed, "sumo"), with SUMO's own drivers
// (traffic.sumo_car_follow_model) when the config has `sumo` traffic, and builds the environment.
// `options` may add SUMO options (FCD output, GUI); its network, seed and step are set here.
// Throws: NetworkError, SumoError.
World make_world(const config::Config& config, sumo::SessionOptions options = {});

}  // namespace rampmerge::env
