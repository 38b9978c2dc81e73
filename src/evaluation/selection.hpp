#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "env/merge_env.hpp"
#include "evaluation/eval_table.hpp"

namespace rampmerge::evaluation {

// One checkpoint's score on the evaluation cells: a row of RUN_DIR/selection.csv.
struct SelectionRow {
  std::string checkpoint;  // file name within RUN_DIR/checkpoints
  int64_t episode = 0;     // training episodes behind it
  int64_t cells = 0;       // grid cells it was tested on
  int64_t episodes = 0;    // test episodes
  int64_t collisions = 0;  // ego collisions over every policy
  int64_t stalls = 0;
  int64_t traffic_collisions = 0;
  double mean_accel = 0.0;  // m/s^2 over the ego's steps with a > 0
  double mean_decel = 0.0;  // m/s^2 (magnitude) over its steps with a < 0
  int64_t accel_steps = 0;
  int64_t decel_steps = 0;
  int64_t excess = 0;        // collisions above the best achievable, summed over cells
  int64_t excess_cells = 0;  // cells with excess > 0

  bool operator==(const SelectionRow&) const = default;
};

// The columns of selection.csv.
inline constexpr const char* kSelectionHeader =
    "checkpoint,episode,cells,episodes,collisions,stalls,traffic_collisions,mean_accel,mean_decel,"
    "accel_steps,"
    "decel_steps,excess,excess_cells";

// The grid cells that score checkpoints: every cell at fraction 1, else an evenly spread share
// (cell i is used when floor(i * f) changes), at least one cell. Empty at fraction 0.
std::vector<size_t> evaluation_cells(size_t grid_size, double fraction);

// Sums a standard test's rows into a score; excess is over the best achievable (eval_table.hpp:
// only collisions beyond what no merge controller avoids count).
SelectionRow score(const ShardResults& results);

// Tests `checkpoint` (its merge network as the ego, its traffic network as reactive traffic) on
// `cells` of the config's grid, with `random_episodes` random-traffic episodes per cell.
// Throws: CheckpointError, SumoError.
SelectionRow score_checkpoint(const config::Config& config, env::MergeEnv& env,
                              const std::filesystem::path& checkpoint, int64_t episode,
                              const std::vector<size_t>& cells, int random_episodes);

// How the best controller is chosen (docs/model.md §7).
struct SelectionRule {
  double max_stall_fraction = 0.01;  // select.max_stall_fraction

  bool operator==(const SelectionRule&) const = default;
};

// True if the row stalls in at most max_stall_fraction of its episodes: only such rows compete
// on collisions (a controller that waits on the ramp has not merged).
bool qualifies(const SelectionRow& row, const SelectionRule& rule);

// The best row: among the rows that qualify, the fewest collisions; if none qualifies, the fewest
// collisions + stalls. Ties go to the lower excess over the best achievable, then fewer cells with
// excess, then the earliest checkpoint. Precondition: rows is not empty.
size_t pick_best(const std::vector<SelectionRow>& rows, const SelectionRule& rule);

// The indices of the (at most) k best rows, best first, in pick_best's order.
std::vector<size_t> best_rows(const std::vector<SelectionRow>& rows, size_t k,
                              const SelectionRule& rule);

// selection.csv as text, and back. Throws: IoError naming the file and line when malformed.
std::string selection_csv(const std::vector<SelectionRow>& rows);
std::vector<SelectionRow> parse_selection(const std::string& text, const std::string& source);

// Reads RUN_DIR/selection.csv (empty if there is none). Throws: IoError if it is malformed.
std::vector<SelectionRow> read_selection(const std::filesystem::path& run_dir);

// Writes RUN_DIR/<file> (rows sorted by episode; selection.csv, or finalists.csv for the
// finalists' full standard tests) and copies the best row's checkpoint from RUN_DIR/checkpoints
// to RUN_DIR/best.ckpt, both atomically. Returns the best row.
// Throws: IoError. Precondition: rows is not empty.
SelectionRow publish_selection(const std::filesystem::path& run_dir, std::vector<SelectionRow> rows,
                               const SelectionRule& rule,
                               const std::string& file = "selection.csv");

// Reads RUN_DIR/finalists.csv (empty if there is none). Throws: IoError if it is malformed.
std::vector<SelectionRow> read_finalists(const std::filesystem::path& run_dir);

// The episode count in a checkpoint file name (ckpt_0000025000.ckpt -> 25000), or -1.
int64_t checkpoint_episode(const std::filesystem::path& file);

}  // namespace rampmerge::evaluation
