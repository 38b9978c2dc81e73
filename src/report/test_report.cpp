#include "report/test_report.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <map>
#include <sstream>

#include "core/atomic_file.hpp"
#include "report/format.hpp"
#include "rampmerge/version.hpp"

namespace rampmerge::report {

using evaluation::CellStats;
using evaluation::EvalTable;
using nlohmann::json;

namespace {

// Sums of CellStats over some rows.
struct Totals {
  int64_t episodes = 0, collisions = 0, stalls = 0, traffic_collisions = 0, successes = 0, steps = 0;
  int64_t accel_steps = 0, decel_steps = 0;
  double accel_sum = 0.0, decel_sum = 0.0;

  void add(const CellStats& r) {
    episodes += r.episodes;
    collisions += r.collisions;
    stalls += r.stalls;
    traffic_collisions += r.traffic_collisions;
    successes += r.successes;
    steps += r.steps;
    accel_steps += r.accel_steps;
    decel_steps += r.decel_steps;
    accel_sum += r.accel_sum;
    decel_sum += r.decel_sum;
  }
  json to_json() const {
    return {{"episodes", episodes},
            {"collisions", collisions},
            {"stalls", stalls},
            {"traffic_collisions", traffic_collisions},
            {"successes", successes},
            {"steps", steps},
            {"accel_steps", accel_steps},
            {"decel_steps", decel_steps},
            {"occurrence_difference", accel_steps - decel_steps},
            {"mean_accel", accel_steps ? accel_sum / double(accel_steps) : 0.0},
            {"mean_decel", decel_steps ? decel_sum / double(decel_steps) : 0.0},
            {"collision_rate", episodes ? double(collisions) / double(episodes) : 0.0}};
  }
};

// Excess over one ideal table, summed over cells.
struct Excess {
  int64_t total = 0;
  int64_t cells = 0;         // cells with excess > 0
  int64_t below_ideal = 0;   // cells with excess < 0 (the controller beat the ideal search)
  int64_t unavoidable = 0;   // cells the table marks unavoidable

  void add(int64_t e, bool u) {
    total += e;
    cells += e > 0;
    below_ideal += e < 0;
    unavoidable += u;
  }
  json to_json() const {
    return {{"excess", total}, {"excess_cells", cells}, {"below_ideal_cells", below_ideal},
            {"unavoidable_cells", unavoidable}};
  }
};

std::string fixed3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

int policy_index(const EvalTable& t, config::TrafficPolicy p) {
  for (size_t i = 0; i < t.policies.size(); ++i) {
    if (t.policies[i] == p) return int(i);
  }
  return -1;
}

}  // namespace

std::string collisions_csv(const EvalTable& t) {
  std::string s = "gap,ramp_length,differential,policy,episodes,collisions,stalls,mean_accel,mean_decel,"
                  "accel_steps,decel_steps\n";
  for (size_t c = 0; c < t.grid.size(); ++c) {
    const auto& cell = t.grid[c];
    for (size_t p = 0; p < t.policies.size(); ++p) {
      const CellStats& r = t.at(c, p);
      s += number(cell.gap_m) + "," + number(cell.ramp_length_m) + "," + number(cell.differential_m) + "," +
           std::string(config::to_string(r.policy)) + "," + std::to_string(r.episodes) + "," +
           std::to_string(r.collisions) + "," + std::to_string(r.stalls) + "," + number(r.mean_accel()) + "," +
           number(r.mean_decel()) + "," + std::to_string(r.accel_steps) + "," + std::to_string(r.decel_steps) +
           "\n";
    }
  }
  return s;
}

std::string summary_json(const config::Config& config, const EvalTable& t) {
  Totals all;
  std::map<std::string, Totals> per_policy;
  std::map<double, Totals> per_gap;
  for (size_t c = 0; c < t.grid.size(); ++c) {
    for (size_t p = 0; p < t.policies.size(); ++p) {
      const CellStats& r = t.at(c, p);
      all.add(r);
      per_policy[std::string(config::to_string(r.policy))].add(r);
      per_gap[t.grid[c].gap_m].add(r);
    }
  }

  json j;
  j["command"] = "test";
  j["ego"] = t.ego;
  j["scene"] = config::to_string(config.scene.kind);
  j["config"] = config.source_file.string();
  j["config_hash"] = config::config_hash(config);
  j["seed"] = config.seed;
  j["git_sha"] = kGitSha;
  j["grid"] = {{"gaps_m", config.test.gaps_m},
               {"ramp_lengths_m", config.test.ramp_lengths_m},
               {"differentials_m", config.test.differentials_m},
               {"cells", t.grid.size()}};
  json pols = json::array();
  for (auto p : t.policies) pols.push_back(config::to_string(p));
  j["policies"] = pols;
  json skipped = json::array();
  for (const auto& s : t.skipped) skipped.push_back({{"policy", config::to_string(s.policy)}, {"reason", s.reason}});
  j["skipped_policies"] = skipped;

  j["totals"] = all.to_json();
  j["collisions"] = all.collisions;
  j["stalls"] = all.stalls;
  j["traffic_collisions"] = all.traffic_collisions;
  json pp = json::object();
  for (const auto& [name, tot] : per_policy) pp[name] = tot.to_json();
  j["per_policy"] = pp;
  json pg = json::object();
  for (const auto& [gap, tot] : per_gap) pg[number(gap)] = tot.to_json();
  j["per_gap"] = pg;

  // excess over the ideal tables (SPEC section 8): controller collisions minus the ideal's, per cell
  if (!t.ideal.empty()) {
    const int constant = policy_index(t, config::TrafficPolicy::kConstant);
    Excess coop, evc;
    std::map<double, Excess> coop_gap, evc_gap;
    for (size_t c = 0; c < t.grid.size(); ++c) {
      int64_t col = 0, eps = 0;
      for (size_t p = 0; p < t.policies.size(); ++p) {
        col += t.at(c, p).collisions;
        eps += t.at(c, p).episodes;
      }
      // a cooperatively unavoidable cell is a collision whatever the traffic does: every episode
      const bool u_coop = t.ideal[c].cooperative;
      const int64_t e_coop = col - (u_coop ? eps : 0);
      coop.add(e_coop, u_coop);
      coop_gap[t.grid[c].gap_m].add(e_coop, u_coop);
      // ego_vs_constant describes the constant policy's one episode
      if (constant >= 0) {
        const bool u_evc = t.ideal[c].ego_vs_constant;
        const CellStats& r = t.at(c, size_t(constant));
        const int64_t e_evc = r.collisions - (u_evc ? r.episodes : 0);
        evc.add(e_evc, u_evc);
        evc_gap[t.grid[c].gap_m].add(e_evc, u_evc);
      }
    }
    json ideal;
    json cj = coop.to_json();
    json cg = json::object();
    for (const auto& [gap, e] : coop_gap) cg[number(gap)] = e.to_json();
    cj["per_gap"] = cg;
    cj["compared_with"] = "collisions over every policy's episodes";
    ideal["cooperative"] = cj;
    if (constant >= 0) {
      json ej = evc.to_json();
      json eg = json::object();
      for (const auto& [gap, e] : evc_gap) eg[number(gap)] = e.to_json();
      ej["per_gap"] = eg;
      ej["compared_with"] = "collisions of the constant policy's episode";
      ideal["ego_vs_constant"] = ej;
    } else {
      ideal["ego_vs_constant"] = nullptr;
    }
    j["ideal"] = ideal;
  } else {
    j["ideal"] = nullptr;
  }
  return j.dump(2) + "\n";
}

std::string tables_markdown(const config::Config& config, const EvalTable& t) {
  const auto& test = config.test;
  std::ostringstream os;
  os << "# Standard test: ego `" << t.ego << "`\n\n"
     << "Scene `" << config::to_string(config.scene.kind) << "`, " << t.grid.size() << " cells, policies";
  for (auto p : t.policies) os << " " << config::to_string(p);
  os << ". Cells: collision frequency in % of the cell's episodes. Rows: ramp length L (m); columns: "
        "start differential d (m).\n";
  for (const auto& s : t.skipped) {
    os << "\n> Not run: " << config::to_string(s.policy) << " traffic (" << s.reason << ").\n";
  }
  if (!t.ideal.empty()) {
    os << "\nMarks: **bold**: unavoidable in the cooperative ideal table; *italic*: unavoidable only against "
          "constant traffic (ego_vs_constant).\n";
  }

  // the summary per policy
  std::vector<std::string> head{"policy", "episodes", "collisions", "stalls", "traffic collisions",
                                "mean accel (m/s^2)", "mean decel (m/s^2)", "accel - decel steps"};
  std::vector<std::vector<std::string>> rows;
  Totals all;
  for (size_t p = 0; p < t.policies.size(); ++p) {
    Totals tot;
    for (size_t c = 0; c < t.grid.size(); ++c) tot.add(t.at(c, p));
    for (size_t c = 0; c < t.grid.size(); ++c) all.add(t.at(c, p));
    const json j = tot.to_json();
    rows.push_back({std::string(config::to_string(t.policies[p])), std::to_string(tot.episodes),
                    std::to_string(tot.collisions), std::to_string(tot.stalls), std::to_string(tot.traffic_collisions),
                    fixed3(j["mean_accel"].get<double>()), fixed3(j["mean_decel"].get<double>()),
                    std::to_string(tot.accel_steps - tot.decel_steps)});
  }
  const json ja = all.to_json();
  rows.push_back({"all", std::to_string(all.episodes), std::to_string(all.collisions), std::to_string(all.stalls),
                  std::to_string(all.traffic_collisions), fixed3(ja["mean_accel"].get<double>()),
                  fixed3(ja["mean_decel"].get<double>()), std::to_string(all.accel_steps - all.decel_steps)});
  os << "\n## Summary\n\n" << markdown_table(head, rows);

  // one table per gap over some of the policies
  auto index_of = [&](double v, const std::vector<double>& axis) {
    for (size_t i = 0; i < axis.size(); ++i) {
      if (axis[i] == v) return i;
    }
    return axis.size();
  };
  const size_t nL = test.ramp_lengths_m.size(), nd = test.differentials_m.size();
  auto gap_tables = [&](const std::vector<size_t>& pols) {
    for (double gap : test.gaps_m) {
      std::vector<std::string> header{"L \\ d"};
      for (double d : test.differentials_m) header.push_back(number(d));
      std::vector<std::vector<std::string>> cells(nL, std::vector<std::string>(nd + 1, "-"));
      for (size_t i = 0; i < nL; ++i) cells[i][0] = number(test.ramp_lengths_m[i]);
      int64_t col = 0, eps = 0;
      for (size_t c = 0; c < t.grid.size(); ++c) {
        const auto& g = t.grid[c];
        if (g.gap_m != gap) continue;
        const size_t i = index_of(g.ramp_length_m, test.ramp_lengths_m);
        const size_t k = index_of(g.differential_m, test.differentials_m);
        if (i == nL || k == nd) continue;
        int64_t cc = 0, ce = 0;
        for (size_t p : pols) {
          cc += t.at(c, p).collisions;
          ce += t.at(c, p).episodes;
        }
        col += cc;
        eps += ce;
        std::string v = percent(cc, ce);
        if (!t.ideal.empty()) {
          if (t.ideal[c].cooperative) {
            v = "**" + v + "**";
          } else if (t.ideal[c].ego_vs_constant) {
            v = "*" + v + "*";
          }
        }
        cells[i][k + 1] = v;
      }
      os << "\n### gap " << number(gap) << " m: " << col << " collisions in " << eps << " episodes ("
         << percent(col, eps) << " %)\n\n"
         << markdown_table(header, cells);
    }
  };
  std::vector<size_t> every(t.policies.size());
  for (size_t p = 0; p < every.size(); ++p) every[p] = p;
  os << "\n## All policies mixed\n";
  gap_tables(every);
  for (size_t p = 0; p < t.policies.size(); ++p) {
    os << "\n## Traffic policy " << config::to_string(t.policies[p]) << "\n";
    gap_tables({p});
  }
  return os.str();
}

void write_test_report(const std::filesystem::path& dir, const config::Config& config, const EvalTable& table) {
  write_file_atomic(dir / "collisions.csv", collisions_csv(table));
  write_file_atomic(dir / "summary.json", summary_json(config, table));
  write_file_atomic(dir / "tables.md", tables_markdown(config, table));
}

}  // namespace rampmerge::report
