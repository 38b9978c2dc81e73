#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/error.hpp"
#include "ideal/oracle.hpp"
#include "report/ideal_report.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::app {

namespace {

struct IdealArgs {
  std::string config;
  std::string out;
};

int run_ideal(const IdealArgs& a) {
  const config::Config cfg = load(a.config, std::nullopt);
  const auto grid = scenario::test_grid(cfg.test);
  if (grid.empty()) throw ConfigError(a.config + ": the test grid is empty");
  // ideal.csv and ideal.md are keyed by (gap, L, d); the standard test computes the bounds of
  // every speed of a speed axis itself (bounds.csv)
  if (cfg.test.speeds_mps.size() > 1)
    throw ConfigError(a.config + ": key 'test.speeds_mps' lists " +
                      std::to_string(cfg.test.speeds_mps.size()) +
                      " speeds; `rampmerge ideal` tables one speed at a time (give a config with "
                      "one speed; `rampmerge test` writes every speed's bounds in bounds.csv)");
  spdlog::info("ideal: {} cells of {} ({} gaps x {} ramp lengths x {} differentials)", grid.size(),
               config::to_string(cfg.scene.kind), cfg.test.gaps_m.size(),
               cfg.test.ramp_lengths_m.size(), cfg.test.differentials_m.size());

  ideal::Oracle oracle(cfg);
  std::vector<ideal::CellSolution> cells;
  Progress progress("ideal", int64_t(grid.size()), cfg.train.progress_interval_s);
  int coop = 0, evc = 0;
  for (const auto& cell : grid) {
    cells.push_back(oracle.solve(cell));
    coop += cells.back().cooperative.unavoidable;
    evc += cells.back().ego_vs_constant.unavoidable;
    progress.update(int64_t(cells.size()), "unavoidable: cooperative " + std::to_string(coop) +
                                               ", ego_vs_constant " + std::to_string(evc));
  }
  progress.finish();
  report::write_ideal(a.out, cfg, cells);
  std::printf("%zu cells in %.2f s; unavoidable: cooperative %d, ego_vs_constant %d\n", grid.size(),
              progress.elapsed_s(), coop, evc);
  std::printf("wrote %s\n", (std::filesystem::path(a.out) / "ideal.csv").c_str());
  return 0;
}

}  // namespace

void add_ideal(CLI::App& app, std::function<int()>& run) {
  auto a = std::make_shared<IdealArgs>();
  CLI::App* cmd = app.add_subcommand(
      "ideal",
      "Compute the ideal tables (cooperative, ego_vs_constant) of the test grid by exhaustive "
      "search, "
      "without SUMO; writes DIR/ideal.csv, DIR/ideal.md and DIR/ideal_plans.csv");
  cmd->add_option("--config", a->config, "Config file (TOML), e.g. configs/three_vehicle.toml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Output folder (created if missing)")->required();
  cmd->callback([&run, a] { run = [a] { return run_ideal(*a); }; });
}

}  // namespace rampmerge::app
