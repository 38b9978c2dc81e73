#pragma once
// Test helper: a real SUMO session, bridge and environment on any geometry folder, started with
// the network's own SUMO inputs (scenario::sumo_options: its route files), as app::make_world is.

#include <memory>

#include "env/merge_env.hpp"
#include "geometry/geometry_util.hpp"
#include "sumo/bridge.hpp"
#include "sumo/session.hpp"

namespace rampmerge::testing {

struct GeometryWorld {
  config::Config config;
  scenario::Geometry geometry;
  std::unique_ptr<sumo::SumoSession> session;
  std::unique_ptr<sumo::Bridge> bridge;
  std::unique_ptr<env::MergeEnv> env;

  explicit GeometryWorld(config::Config c) : config(std::move(c)) {
    geometry = scenario::load_geometry(config.scene.network_dir);
    sumo::SessionOptions o;
    o.net_file = geometry.net_file;
    o.seed = config.seed;
    o.step_length_s = config.scene.limits.dt_s;
    o.extra_args = scenario::sumo_options(geometry);
    session = std::make_unique<sumo::SumoSession>(o);
    bridge = std::make_unique<sumo::Bridge>(*session, geometry, config.scene.limits);
    env = std::make_unique<env::MergeEnv>(config, *bridge);
  }
};

}  // namespace rampmerge::testing
