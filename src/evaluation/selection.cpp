#include "evaluation/selection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "evaluation/ego_spec.hpp"
#include "evaluation/standard_test.hpp"

namespace rampmerge::evaluation {

std::vector<size_t> evaluation_cells(size_t grid_size, double fraction) {
  std::vector<size_t> cells;
  if (grid_size == 0 || !(fraction > 0.0)) return cells;
  if (fraction >= 1.0) {
    for (size_t i = 0; i < grid_size; ++i) cells.push_back(i);
    return cells;
  }
  // cell i joins when floor((i + 1) f) > floor(i f): evenly spread over gaps, ramps, differentials
  for (size_t i = 0; i < grid_size; ++i) {
    if (std::floor(double(i + 1) * fraction) > std::floor(double(i) * fraction)) cells.push_back(i);
  }
  if (cells.empty()) cells.push_back(0);
  return cells;
}

SelectionRow score(const ShardResults& results) {
  SelectionRow s;
  double accel_sum = 0.0, decel_sum = 0.0;
  // cell -> (collisions of the rows with a bound, bound)
  std::map<int64_t, std::pair<int64_t, int64_t>> per_cell;
  for (const CellStats& r : results.rows) {
    s.episodes += r.episodes;
    s.collisions += r.collisions;
    s.stalls += r.stalls;
    s.traffic_collisions += r.traffic_collisions;
    s.accel_steps += r.accel_steps;
    s.decel_steps += r.decel_steps;
    accel_sum += r.accel_sum;
    decel_sum += r.decel_sum;
    per_cell[r.cell];
  }
  // the fewest collisions any merge controller can have in each cell's episodes
  std::map<int64_t, const CellIdeal*> ideal;
  for (const CellIdeal& i : results.ideal) ideal[i.cell] = &i;
  for (const CellStats& r : results.rows) {
    const auto it = ideal.find(r.cell);
    if (it == ideal.end()) continue;
    // rows without a bound (`sumo` traffic) take no part in the excess
    if (const auto bound = best_achievable(*it->second, r)) {
      per_cell[r.cell].first += r.collisions;
      per_cell[r.cell].second += *bound;
    }
  }
  s.mean_accel = s.accel_steps ? accel_sum / double(s.accel_steps) : 0.0;
  s.mean_decel = s.decel_steps ? decel_sum / double(s.decel_steps) : 0.0;
  s.cells = int64_t(per_cell.size());
  for (const auto& [cell, cb] : per_cell) {
    if (!ideal.count(cell)) continue;
    const int64_t e = cb.first - cb.second;
    s.excess += e;
    s.excess_cells += e > 0;
  }
  return s;
}

SelectionRow score_checkpoint(const config::Config& config, env::MergeEnv& env,
                              const std::filesystem::path& checkpoint, int64_t episode,
                              const std::vector<size_t>& cells, int random_episodes) {
  config::Config c = config;
  c.test.random_episodes = random_episodes;
  EgoSpec ego;
  ego.kind = EgoSpec::Kind::kCheckpoint;
  ego.name = "checkpoint";
  ego.checkpoint = checkpoint;
  StandardTest test(c, ego, std::nullopt);
  SelectionRow row = score(test.run(env, cells));
  row.checkpoint = checkpoint.filename().string();
  row.episode = episode;
  return row;
}

bool qualifies(const SelectionRow& r, const SelectionRule& rule) {
  return double(r.stalls) <= rule.max_stall_fraction * double(r.episodes);
}

namespace {
// rows that qualify first, by collisions; the others by collisions + stalls
auto pick_key(const SelectionRow& r, const SelectionRule& rule) {
  const bool q = qualifies(r, rule);
  return std::make_tuple(!q, q ? r.collisions : r.collisions + r.stalls, r.excess, r.excess_cells,
                         r.episode);
}
}  // namespace

size_t pick_best(const std::vector<SelectionRow>& rows, const SelectionRule& rule) {
  size_t best = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    if (pick_key(rows[i], rule) < pick_key(rows[best], rule)) best = i;
  }
  return best;
}

std::vector<size_t> best_rows(const std::vector<SelectionRow>& rows, size_t k,
                              const SelectionRule& rule) {
  std::vector<size_t> order(rows.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return pick_key(rows[a], rule) < pick_key(rows[b], rule);
  });
  order.resize(std::min(k, order.size()));
  return order;
}

std::string selection_csv(const std::vector<SelectionRow>& rows) {
  std::string s = std::string(kSelectionHeader) + "\n";
  for (const auto& r : rows) {
    s += r.checkpoint + "," + std::to_string(r.episode) + "," + std::to_string(r.cells) + "," +
         std::to_string(r.episodes) + "," + std::to_string(r.collisions) + "," +
         std::to_string(r.stalls) + "," + std::to_string(r.traffic_collisions) + "," +
         format::number(r.mean_accel) + "," + format::number(r.mean_decel) + "," +
         std::to_string(r.accel_steps) + "," + std::to_string(r.decel_steps) + "," +
         std::to_string(r.excess) + "," + std::to_string(r.excess_cells) + "\n";
  }
  return s;
}

std::vector<SelectionRow> parse_selection(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line != kSelectionHeader) {
    throw IoError(source + ":1: not a selection.csv (expected the header '" +
                  std::string(kSelectionHeader) + "')");
  }
  std::vector<SelectionRow> rows;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (f.size() != 13)
      throw IoError(source + ":" + std::to_string(n) + ": expected 13 fields, found " +
                    std::to_string(f.size()));
    try {
      SelectionRow r;
      r.checkpoint = f[0];
      r.episode = std::stoll(f[1]);
      r.cells = std::stoll(f[2]);
      r.episodes = std::stoll(f[3]);
      r.collisions = std::stoll(f[4]);
      r.stalls = std::stoll(f[5]);
      r.traffic_collisions = std::stoll(f[6]);
      r.mean_accel = std::stod(f[7]);
      r.mean_decel = std::stod(f[8]);
      r.accel_steps = std::stoll(f[9]);
      r.decel_steps = std::stoll(f[10]);
      r.excess = std::stoll(f[11]);
      r.excess_cells = std::stoll(f[12]);
      rows.push_back(r);
    } catch (const std::exception&) {
      throw IoError(source + ":" + std::to_string(n) + ": malformed row '" + line + "'");
    }
  }
  return rows;
}

namespace {
std::vector<SelectionRow> read_rows(const std::filesystem::path& p) {
  std::error_code ec;
  if (!std::filesystem::exists(p, ec)) return {};
  return parse_selection(read_file(p), p.string());
}
}  // namespace

std::vector<SelectionRow> read_selection(const std::filesystem::path& run_dir) {
  return read_rows(run_dir / "selection.csv");
}

std::vector<SelectionRow> read_finalists(const std::filesystem::path& run_dir) {
  return read_rows(run_dir / "finalists.csv");
}

SelectionRow publish_selection(const std::filesystem::path& run_dir, std::vector<SelectionRow> rows,
                               const SelectionRule& rule, const std::string& file) {
  std::sort(rows.begin(), rows.end(), [](const SelectionRow& a, const SelectionRow& b) {
    return a.episode != b.episode ? a.episode < b.episode : a.checkpoint < b.checkpoint;
  });
  write_file_atomic(run_dir / file, selection_csv(rows));
  const SelectionRow best = rows[pick_best(rows, rule)];
  write_file_atomic(run_dir / "best.ckpt", read_file(run_dir / "checkpoints" / best.checkpoint));
  write_file_atomic(run_dir / "best.csv", selection_csv({best}));  // which one it is, and its score
  return best;
}

int64_t checkpoint_episode(const std::filesystem::path& file) {
  const std::string name = file.filename().string();
  long long e = -1;
  char tail[8] = {0};
  if (std::sscanf(name.c_str(), "ckpt_%lld.%5s", &e, tail) == 2 && std::string(tail) == "ckpt")
    return e;
  return -1;
}

}  // namespace rampmerge::evaluation
