#pragma once
// Test helper: a real SUMO session, bridge and environment on a shipped network.

#include <filesystem>
#include <memory>

#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "scenario/geometry.hpp"
#include "sumo/bridge.hpp"
#include "sumo/session.hpp"

namespace rampmerge::testing {

inline std::filesystem::path source_dir() { return RAMPMERGE_SOURCE_DIR; }

// The shipped config of a scene ("three_vehicle", ...).
inline config::Config shipped_config(const std::string& name) {
  return config::load_config(source_dir() / "configs" / (name + ".toml"));
}

struct SumoWorld {
  config::Config config;
  scenario::Geometry geometry;
  std::unique_ptr<sumo::SumoSession> session;
  std::unique_ptr<sumo::Bridge> bridge;
  std::unique_ptr<env::MergeEnv> env;

  explicit SumoWorld(config::Config c) : config(std::move(c)) {
    geometry = scenario::load_geometry(config.scene.network_dir);
    sumo::SessionOptions o;
    o.net_file = geometry.net_file;
    o.seed = config.seed;
    o.step_length_s = config.scene.limits.dt_s;
    o.extra_args = scenario::sumo_options(geometry);  // the network's route files, if any
    session = std::make_unique<sumo::SumoSession>(o);
    bridge = std::make_unique<sumo::Bridge>(*session, geometry, config.scene.limits);
    env = std::make_unique<env::MergeEnv>(config, *bridge);
  }
};

}  // namespace rampmerge::testing
