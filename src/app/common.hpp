#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "config/config.hpp"
#include "core/error.hpp"
#include "env/world.hpp"

namespace rampmerge::app {

using env::make_world;
using env::World;

// A bad command line found after CLI11's parse: a value of the wrong form, or arguments that do
// not go together. main() exits 2 with the reason and a usage hint, as for CLI11's own errors.
class UsageError : public Error {
 public:
  using Error::Error;
};

// Prints "rampmerge <subcommand>: <reason>" (one line) and a usage hint on stderr; returns 2.
int usage_error(const CLI::App& app, const std::string& reason);

// A CLI11 check that runs `parse(value)`: a rampmerge::Error it throws is the reason the value
// is refused at parse time (exit 2).
template <class Parse>
CLI::Validator parses_with(Parse parse, std::string name) {
  return CLI::Validator(
      [parse = std::move(parse)](std::string& value) -> std::string {
        try {
          parse(value);
        } catch (const Error& e) {
          return e.what();
        }
        return {};
      },
      "", std::move(name));
}

// A CLI11 check that refuses NaN and infinities, which CLI::Range lets through.
CLI::Validator finite_number();

// The number of cores of this machine (at least 1), for worker-process counts.
int host_cores();

// Loads a config and applies a --seed override.
config::Config load(const std::string& file, std::optional<uint64_t> seed);

// A progress line on stderr for long runs: at most one per `interval_s`, starting after the
// first interval, so short runs stay quiet. `before` items of `total` were done by an earlier
// call (a resumed run): the line counts them, and the rate and ETA come from this call's items.
class Progress {
 public:
  Progress(std::string what, int64_t total, double interval_s, int64_t before = 0);
  // Reports `done` items of the total (the earlier call's included) and a free-form status;
  // prints only when the interval has passed.
  void update(int64_t done, const std::string& status);
  // Ends the line if anything was printed.
  void finish();
  double elapsed_s() const;

 private:
  std::string what_;
  int64_t total_;
  int64_t before_;
  double interval_s_;
  std::chrono::steady_clock::time_point start_, last_;
  bool tty_;
  bool printed_ = false;
};

}  // namespace rampmerge::app
