#include "report/ideal_report.hpp"

#include <cstdlib>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "report/format.hpp"

namespace rampmerge::report {

using ideal::Table;

namespace {

constexpr Table kTables[2] = {Table::kCooperative, Table::kEgoVsConstant};

std::string cell_cols(const scenario::GridCell& c) {
  return format::number(c.gap_m) + "," + format::number(c.ramp_length_m) + "," +
         format::number(c.differential_m);
}

// CSV field: quoted when it holds a comma or a quote.
std::string field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string ideal_csv(const std::vector<ideal::CellSolution>& cells) {
  std::string s = "table,gap,ramp_length,differential,unavoidable\n";
  for (Table t : kTables) {
    for (const auto& c : cells) {
      s += std::string(ideal::to_string(t)) + "," + cell_cols(c.cell) + "," +
           (c.table(t).unavoidable ? "1" : "0") + "\n";
    }
  }
  return s;
}

std::string ideal_plans_csv(const std::vector<ideal::CellSolution>& cells) {
  std::string s =
      "table,gap,ramp_length,differential,unavoidable,outcome,steps,margin_m,ego_plan,"
      "front_merge_plan,traffic\n";
  for (Table t : kTables) {
    for (const auto& c : cells) {
      const ideal::Verdict& v = c.table(t);
      s += std::string(ideal::to_string(t)) + "," + cell_cols(c.cell) + "," +
           (v.unavoidable ? "1" : "0") + "," + std::string(reward::to_string(v.outcome)) + "," +
           std::to_string(v.steps) + "," + format::number(v.margin_m) + "," +
           field(v.ego.describe()) + "," + field(v.front_merge ? v.front_merge->describe() : "") +
           "," + field(v.traffic) + "\n";
    }
  }
  return s;
}

std::string ideal_markdown(const config::Config& config,
                           const std::vector<ideal::CellSolution>& cells) {
  const auto& t = config.test;
  std::ostringstream os;
  os << "# Ideal tables\n\n"
     << "Scene `" << config::to_string(config.scene.kind) << "`, test speed "
     << format::number(t.speeds_mps.front()) << " m/s, length " << format::number(t.length_m)
     << " m, TIV threshold " << format::number(t.tiv_threshold_s)
     << " s. `X`: unavoidable (no strategy of the search ends without a collision); `.`: "
        "avoidable.\n"
     << "Rows: ramp length L (m); columns: start differential d = x_ego - x_ref (m).\n";
  const auto flags = flags_of(cells);
  for (Table table : kTables) {
    const auto& f = table == Table::kCooperative ? flags.cooperative : flags.ego_vs_constant;
    int total = 0;
    for (const auto& [k, u] : f) total += u;
    os << "\n## " << ideal::to_string(table) << "\n\n"
       << total << " of " << f.size() << " cells unavoidable.\n";
    for (double gap : t.gaps_m) {
      std::vector<std::string> header{"L \\ d"};
      for (double d : t.differentials_m) header.push_back(format::number(d));
      std::vector<std::vector<std::string>> rows;
      int n = 0;
      for (double L : t.ramp_lengths_m) {
        std::vector<std::string> row{format::number(L)};
        for (double d : t.differentials_m) {
          const auto it = f.find({gap, L, d});
          const bool u = it != f.end() && it->second;
          n += u;
          row.push_back(it == f.end() ? "?" : (u ? "X" : "."));
        }
        rows.push_back(row);
      }
      os << "\n### gap " << format::number(gap) << " m (" << n << " unavoidable)\n\n"
         << markdown_table(header, rows);
    }
  }
  return os.str();
}

void write_ideal(const std::filesystem::path& dir, const config::Config& config,
                 const std::vector<ideal::CellSolution>& cells) {
  write_file_atomic(dir / "ideal.csv", ideal_csv(cells));
  write_file_atomic(dir / "ideal_plans.csv", ideal_plans_csv(cells));
  write_file_atomic(dir / "ideal.md", ideal_markdown(config, cells));
}

IdealFlags flags_of(const std::vector<ideal::CellSolution>& cells) {
  IdealFlags f;
  for (const auto& c : cells) {
    f.cooperative[key_of(c.cell)] = c.cooperative.unavoidable;
    f.ego_vs_constant[key_of(c.cell)] = c.ego_vs_constant.unavoidable;
  }
  return f;
}

IdealFlags read_ideal_csv(const std::filesystem::path& file) {
  const std::string text = read_file(file);
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  auto fail = [&](const std::string& why) {
    throw IoError(file.string() + ":" + std::to_string(lineno) + ": " + why);
  };
  IdealFlags f;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1) {
      if (line != "table,gap,ramp_length,differential,unavoidable") {
        fail(
            "not an ideal.csv: the header must be "
            "'table,gap,ramp_length,differential,unavoidable', got '" +
            line + "'");
      }
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> cols;
    std::string col;
    std::istringstream ls(line);
    while (std::getline(ls, col, ',')) cols.push_back(col);
    if (cols.size() != 5) fail("expected 5 columns, got " + std::to_string(cols.size()));
    double v[3];
    for (int i = 0; i < 3; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(cols[size_t(i) + 1].c_str(), &end);
      if (end == cols[size_t(i) + 1].c_str() || *end != '\0')
        fail("'" + cols[size_t(i) + 1] + "' is not a number");
    }
    if (cols[4] != "0" && cols[4] != "1") fail("unavoidable must be 0 or 1, got '" + cols[4] + "'");
    const CellKey k{v[0], v[1], v[2]};
    if (cols[0] == "cooperative") {
      f.cooperative[k] = cols[4] == "1";
    } else if (cols[0] == "ego_vs_constant") {
      f.ego_vs_constant[k] = cols[4] == "1";
    } else {
      fail("unknown table '" + cols[0] + "' (expected cooperative or ego_vs_constant)");
    }
  }
  if (lineno == 0) fail("empty file");
  return f;
}

}  // namespace rampmerge::report
