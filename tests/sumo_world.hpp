#pragma once
// Test helper: a real SUMO session, bridge and environment on a shipped network.

#include <filesystem>
#include <memory>

#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "env/world.hpp"
#include "scenario/geometry.hpp"
#include "sumo/bridge.hpp"
#include "sumo/session.hpp"

namespace rampmerge::testing {

inline std::filesystem::path source_dir() { return RAMPMERGE_SOURCE_DIR; }

// The shipped config of a scene ("three_vehicle", ...).
inline config::Config shipped_config(const std::string& name) {
  return config::load_config(source_dir() / "configs" / (name + ".toml"));
}

// A real SUMO world built exactly as the commands build theirs (env::make_world), holding its
// config.
struct SumoWorld {
  config::Config config;
  scenario::Geometry geometry;
  std::unique_ptr<sumo::SumoSession> session;
  std::unique_ptr<sumo::Bridge> bridge;
  std::unique_ptr<env::MergeEnv> env;

  explicit SumoWorld(config::Config c) : config(std::move(c)) {
    env::World w = env::make_world(config);
    geometry = std::move(w.geometry);
    session = std::move(w.session);
    bridge = std::move(w.bridge);
    env = std::move(w.env);
  }
};

}  // namespace rampmerge::testing
