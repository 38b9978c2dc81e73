// rampmerge: multi-agent DDPG self-play for taper-type on-ramp merging, with SUMO in the loop.
// main() only wires the subcommands; each lives in its own file of src/app/.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <csignal>
#include <exception>
#include <functional>
#include <optional>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/error.hpp"
#include "dist/ranks.hpp"
#include "rampmerge/version.hpp"
#include "sumo/session.hpp"

int main(int argc, char** argv) {
  // a write beyond RLIMIT_FSIZE then fails with EFBIG, an IoError naming the file, instead of
  // SIGXFSZ killing the process
  std::signal(SIGXFSZ, SIG_IGN);

  // humans read spdlog on stderr; stdout carries results (tables, JSON)
  auto logger = spdlog::stderr_color_mt("rampmerge");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");

  // one rank of an MPI job when started by mpirun or srun, else a single process without MPI
  std::optional<rampmerge::dist::Ranks> ranks;
  try {
    ranks.emplace();
  } catch (const rampmerge::Error& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
  if (ranks->size() > 1) {
    // rank 0 reports; the others say only what goes wrong, prefixed with their rank
    spdlog::set_pattern(ranks->root()
                            ? "[%H:%M:%S] %^%l%$ %v"
                            : "[%H:%M:%S] %^%l%$ [rank " + std::to_string(ranks->rank()) + "] %v");
    if (!ranks->root()) spdlog::set_level(spdlog::level::warn);
  }

  CLI::App app{"rampmerge: multi-agent DDPG for highway on-ramp merging, with SUMO in the loop"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rampmerge ") + rampmerge::kVersion + " (" +
                                        rampmerge::kGitSha + ")");
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log debug detail");

  std::function<int()> run;
  rampmerge::app::add_simulate(app, run);
  rampmerge::app::add_train(app, run, *ranks);
  rampmerge::app::add_config(app, run);
  rampmerge::app::add_ideal(app, run);
  rampmerge::app::add_test(app, run, *ranks);
  rampmerge::app::add_select(app, run);
  rampmerge::app::add_replay(app, run);
  rampmerge::app::add_sweep(app, run, *ranks);
  rampmerge::app::add_inspect(app, run);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; a bad command line exits 2 with one line and a usage hint
    if (e.get_exit_code() == 0) return app.exit(e);
    return rampmerge::app::usage_error(app, e.what());
  }
  if (verbose && ranks->root()) spdlog::set_level(spdlog::level::debug);
  // an error on one rank of several ends them all (the others may wait in a collective)
  auto fail = [&](int code) {
    if (ranks->size() > 1) ranks->abort(code);
    return code;
  };
  try {
    return run ? run() : 2;
  } catch (const rampmerge::app::UsageError& e) {
    return fail(rampmerge::app::usage_error(app, e.what()));
  } catch (const rampmerge::Error& e) {
    spdlog::critical("{}", e.what());
    return fail(1);
  } catch (const std::exception& e) {
    spdlog::critical("internal error: {}", e.what());
    return fail(3);
  }
}
