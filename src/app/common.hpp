#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "scenario/geometry.hpp"
#include "sumo/bridge.hpp"
#include "sumo/session.hpp"

namespace rampmerge::app {

// SUMO, the bridge and the environment for one config, in construction order.
struct World {
  scenario::Geometry geometry;
  std::unique_ptr<sumo::SumoSession> session;
  std::unique_ptr<sumo::Bridge> bridge;
  std::unique_ptr<env::MergeEnv> env;
};

// Checks the network folder before SUMO starts, then starts SUMO and builds the environment.
// Throws: NetworkError, SumoError.
World make_world(const config::Config& config, sumo::SessionOptions options = {});

// Loads a config and applies a --seed override.
config::Config load(const std::string& file, std::optional<uint64_t> seed);

// A progress line on stderr for long runs: at most one per `interval_s`, starting after the
// first interval, so short runs stay quiet.
class Progress {
 public:
  Progress(std::string what, int64_t total, double interval_s);
  // Reports `done` items and a free-form status; prints only when the interval has passed.
  void update(int64_t done, const std::string& status);
  // Ends the line if anything was printed.
  void finish();
  double elapsed_s() const;

 private:
  std::string what_;
  int64_t total_;
  double interval_s_;
  std::chrono::steady_clock::time_point start_, last_;
  bool tty_;
  bool printed_ = false;
};

}  // namespace rampmerge::app
