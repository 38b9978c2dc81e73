#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "config/config.hpp"
#include "env/world.hpp"

namespace rampmerge::app {

using env::make_world;
using env::World;

// The number of cores of this machine (at least 1), for worker-process counts.
int host_cores();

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
