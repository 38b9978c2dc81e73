#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "config/config.hpp"
#include "ideal/oracle.hpp"
#include "scenario/scenario.hpp"

namespace rampmerge::report {

// ideal.csv: `table,gap,ramp_length,differential,unavoidable`, the cooperative table first, each
// in grid order (gap, ramp length, differential); unavoidable is 0 or 1.
std::string ideal_csv(const std::vector<ideal::CellSolution>& cells);

// ideal_plans.csv: what the oracle chose per table and cell: outcome, steps, clearance, the ego's
// plan, the front merge vehicle's plan (full scene) and the traffic strategy.
std::string ideal_plans_csv(const std::vector<ideal::CellSolution>& cells);

// ideal.md: per table, one table per gap with ramp lengths as rows and differentials as columns;
// X marks an unavoidable cell.
std::string ideal_markdown(const config::Config& config,
                           const std::vector<ideal::CellSolution>& cells);

// Writes ideal.csv, ideal_plans.csv and ideal.md into `dir`, each atomically. Throws: IoError.
void write_ideal(const std::filesystem::path& dir, const config::Config& config,
                 const std::vector<ideal::CellSolution>& cells);

// The unavoidable flags of one ideal table, by cell (gap, ramp length, differential).
using CellKey = std::tuple<double, double, double>;
inline CellKey key_of(const scenario::GridCell& c) {
  return {c.gap_m, c.ramp_length_m, c.differential_m};
}
struct IdealFlags {
  std::map<CellKey, bool> cooperative;
  std::map<CellKey, bool> ego_vs_constant;
};
IdealFlags flags_of(const std::vector<ideal::CellSolution>& cells);

// Reads an ideal.csv. Throws: IoError naming the file, the line and what is wrong.
IdealFlags read_ideal_csv(const std::filesystem::path& file);

}  // namespace rampmerge::report
