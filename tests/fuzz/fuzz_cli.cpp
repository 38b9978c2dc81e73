// libFuzzer harness: the command line of every subcommand, parsed as main() parses it (CLI11
// with the project's validators), without running the command. The input is the arguments
// after `rampmerge`, separated by NUL bytes; the first picks the subcommand.
#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "dist/ranks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static rampmerge::dist::Ranks ranks;  // one process, no MPI
  std::vector<std::string> args{"rampmerge"};
  std::string cur;
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == 0) {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += static_cast<char>(data[i]);
    }
  }
  args.push_back(cur);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());

  CLI::App app{"rampmerge"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rampmerge fuzz"));
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log debug detail");
  std::function<int()> run;
  rampmerge::app::add_simulate(app, run);
  rampmerge::app::add_train(app, run, ranks);
  rampmerge::app::add_config(app, run);
  rampmerge::app::add_ideal(app, run);
  rampmerge::app::add_test(app, run, ranks);
  rampmerge::app::add_select(app, run);
  rampmerge::app::add_replay(app, run);
  rampmerge::app::add_sweep(app, run, ranks);
  try {
    app.parse(int(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
  }
  return 0;
}
