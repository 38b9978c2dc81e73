#include "report/test_report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "core/assert.hpp"
#include "core/atomic_file.hpp"
#include "core/format.hpp"
#include "rampmerge/version.hpp"
#include "report/format.hpp"

namespace rampmerge::report {

using evaluation::CellStats;
using evaluation::EvalTable;
using nlohmann::json;

namespace {

// Sums of CellStats over some rows.
struct Totals {
  int64_t episodes = 0, collisions = 0, front_collisions = 0, stalls = 0, traffic_collisions = 0,
          successes = 0, steps = 0;
  int64_t accel_steps = 0, decel_steps = 0;
  double accel_sum = 0.0, decel_sum = 0.0;
  int64_t post_merge_collisions = 0, merges = 0, rss_violations = 0, shield_interventions = 0;
  double rss_violation_time_s = 0.0;
  double rss_min_margin_m = std::numeric_limits<double>::infinity();
  double min_ttc_s = std::numeric_limits<double>::infinity();
  bool ssm = false;
  int64_t ssm_conflicts = 0;
  double ssm_min_ttc_s = std::numeric_limits<double>::infinity();
  double ssm_max_drac_mps2 = 0.0;
  double ssm_min_pet_s = std::numeric_limits<double>::infinity();

  void add(const CellStats& r) {
    if (r.ssm) {
      ssm = true;
      ssm_conflicts += r.ssm_conflicts;
      ssm_min_ttc_s = std::min(ssm_min_ttc_s, r.ssm_min_ttc_s);
      ssm_max_drac_mps2 = std::max(ssm_max_drac_mps2, r.ssm_max_drac_mps2);
      ssm_min_pet_s = std::min(ssm_min_pet_s, r.ssm_min_pet_s);
    }
    post_merge_collisions += r.post_merge_collisions;
    merges += r.merges;
    rss_violations += r.rss_violations;
    shield_interventions += r.shield_interventions;
    rss_violation_time_s += r.rss_violation_time_s;
    rss_min_margin_m = std::min(rss_min_margin_m, r.rss_min_margin_m);
    min_ttc_s = std::min(min_ttc_s, r.min_ttc_s);
    episodes += r.episodes;
    collisions += r.collisions;
    front_collisions += r.front_collisions;
    stalls += r.stalls;
    traffic_collisions += r.traffic_collisions;
    successes += r.successes;
    steps += r.steps;
    accel_steps += r.accel_steps;
    decel_steps += r.decel_steps;
    accel_sum += r.accel_sum;
    decel_sum += r.decel_sum;
  }
  // The merge-collision rate over the episodes not ended by a collision among traffic alone
  // (docs/model.md §6: those end before the ego has acted, and would flatter a waiting ego).
  double uncensored_rate() const {
    const int64_t n = episodes - traffic_collisions;
    return n > 0 ? double(collisions) / double(n) : 0.0;
  }
  // The safety figures (docs/model.md §8, "Safety"); none of them changes the collision counts.
  json safety_json() const {
    auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    json sumo_ssm = nullptr;  // not measured
    if (ssm) {
      sumo_ssm = {{"conflicts", ssm_conflicts},
                  {"min_ttc_s", finite(ssm_min_ttc_s)},
                  {"max_drac_mps2", ssm_max_drac_mps2},
                  {"min_pet_s", finite(ssm_min_pet_s)}};
    }
    return {{"post_merge_collisions", post_merge_collisions},
            {"sumo_ssm", sumo_ssm},
            {"merges", merges},
            {"rss_violations_at_merge", rss_violations},
            {"rss_violation_rate", merges ? double(rss_violations) / double(merges) : 0.0},
            {"mean_rss_violation_time_s", merges ? rss_violation_time_s / double(merges) : 0.0},
            {"rss_min_margin_m", finite(rss_min_margin_m)},
            {"min_ttc_s", finite(min_ttc_s)},
            {"shield_interventions", shield_interventions}};
  }
  json to_json() const {
    return {{"episodes", episodes},
            {"collisions", collisions},
            {"front_collisions", front_collisions},
            {"stalls", stalls},
            {"traffic_collisions", traffic_collisions},
            {"successes", successes},
            {"steps", steps},
            {"accel_steps", accel_steps},
            {"decel_steps", decel_steps},
            {"occurrence_difference", accel_steps - decel_steps},
            {"mean_accel", accel_steps ? accel_sum / double(accel_steps) : 0.0},
            {"mean_decel", decel_steps ? decel_sum / double(decel_steps) : 0.0},
            {"collision_rate", episodes ? double(collisions) / double(episodes) : 0.0},
            {"uncensored_episodes", episodes - traffic_collisions},
            {"uncensored_collision_rate", uncensored_rate()}};
  }
};

// Excess over one ideal table, summed over cells.
struct Excess {
  int64_t total = 0;
  int64_t cells = 0;        // cells with excess > 0
  int64_t below_ideal = 0;  // cells with excess < 0 (the controller beat the ideal search)
  int64_t unavoidable = 0;  // cells the table marks unavoidable (in at least one episode)
  int64_t unavoidable_episodes = -1;  // episodes it marks unavoidable (tables counted per episode)

  void add(int64_t e, bool u, int64_t u_episodes = -1) {
    total += e;
    cells += e > 0;
    below_ideal += e < 0;
    unavoidable += u;
    if (u_episodes >= 0)
      unavoidable_episodes = std::max<int64_t>(unavoidable_episodes, 0) + u_episodes;
  }
  json to_json() const {
    json j = {{"excess", total},
              {"excess_cells", cells},
              {"below_ideal_cells", below_ideal},
              {"unavoidable_cells", unavoidable}};
    if (unavoidable_episodes >= 0) j["unavoidable_episodes"] = unavoidable_episodes;
    return j;
  }
};

int policy_index(const EvalTable& t, config::TrafficPolicy p) {
  for (size_t i = 0; i < t.policies.size(); ++i) {
    if (t.policies[i] == p) return int(i);
  }
  return -1;
}

// Every ideal table's excess, summed and per gap. Precondition: t.ideal is not empty.
struct IdealExcess {
  Excess coop, evc, evr, best;
  std::map<double, Excess> coop_gap, evc_gap, evr_gap, best_gap;
  bool has_constant = false, has_random = false;
};

// What one cell's ideal verdicts allow: the fewest collisions any merge controller can have over
// the cell's episodes of every policy run that has a bound (ego_vs_constant for the constant
// episode, ego_vs_random for the random ones, cooperative for the reactive one; `sumo` traffic
// has none and is left out).
struct CellBound {
  int64_t collisions = 0;  // the controller's, every policy with a bound
  int64_t episodes = 0;
  int64_t bound = 0;
};

CellBound cell_bound(const EvalTable& t, size_t c) {
  CellBound b;
  const evaluation::CellIdeal& ideal = t.ideal[c];
  for (size_t p = 0; p < t.rows_per_cell(); ++p) {
    const CellStats& r = t.at(c, p);
    const auto bound = evaluation::best_achievable(ideal, r);
    if (!bound) continue;
    b.collisions += r.collisions;
    b.episodes += r.episodes;
    b.bound += *bound;
  }
  return b;
}

// The policies of the table that no ideal table bounds (`sumo`), in table order.
std::vector<config::TrafficPolicy> unbounded_policies(const EvalTable& t) {
  std::vector<config::TrafficPolicy> out;
  for (auto p : t.policies) {
    if (!evaluation::best_achievable({}, p, 1)) out.push_back(p);
  }
  return out;
}

IdealExcess ideal_excess(const EvalTable& t) {
  IdealExcess x;
  const int constant = policy_index(t, config::TrafficPolicy::kConstant);
  const int random = policy_index(t, config::TrafficPolicy::kRandom);
  x.has_constant = constant >= 0;
  x.has_random = random >= 0;
  for (size_t c = 0; c < t.grid.size(); ++c) {
    const double gap = t.grid[c].gap_m;
    const evaluation::CellIdeal& ideal = t.ideal[c];
    const CellBound b = cell_bound(t, c);
    // a cooperatively unavoidable cell is a collision whatever the traffic does: every episode
    const int64_t e_coop = b.collisions - (ideal.cooperative ? b.episodes : 0);
    x.coop.add(e_coop, ideal.cooperative);
    x.coop_gap[gap].add(e_coop, ideal.cooperative);
    // ego_vs_constant describes the constant policy's one episode
    if (constant >= 0) {
      const CellStats& r = t.at(c, size_t(constant));
      const int64_t u = ideal.ego_vs_constant ? r.episodes : 0;
      x.evc.add(r.collisions - u, ideal.ego_vs_constant);
      x.evc_gap[gap].add(r.collisions - u, ideal.ego_vs_constant);
    }
    // ego_vs_random: the random episodes no ego plan survives, knowing the traffic's draws
    if (random >= 0) {
      const CellStats& r = t.at(c, size_t(random));
      x.evr.add(r.collisions - ideal.ego_vs_random, ideal.ego_vs_random > 0, ideal.ego_vs_random);
      x.evr_gap[gap].add(r.collisions - ideal.ego_vs_random, ideal.ego_vs_random > 0,
                         ideal.ego_vs_random);
    }
    x.best.add(b.collisions - b.bound, b.bound > 0, b.bound);
    x.best_gap[gap].add(b.collisions - b.bound, b.bound > 0, b.bound);
  }
  return x;
}

// The leading "gap,ramp_length,differential," columns of a per-cell CSV row, with a grid of several
// speeds "speed," first.
std::string cell_header(const EvalTable& t) {
  return std::string(t.several_speeds() ? "speed," : "") + "gap,ramp_length,differential,";
}
std::string cell_columns(const EvalTable& t, const scenario::GridCell& cell) {
  return (t.several_speeds() ? format::number(cell.speed_mps) + "," : std::string()) +
         format::number(cell.gap_m) + "," + format::number(cell.ramp_length_m) + "," +
         format::number(cell.differential_m) + ",";
}

// The cells of one speed of `t`, as a table of their own.
EvalTable speed_table(const EvalTable& t, double speed_mps) {
  EvalTable s = t;
  s.grid.clear();
  s.rows.clear();
  s.ideal.clear();
  s.speeds = {speed_mps};
  for (size_t c = 0; c < t.grid.size(); ++c) {
    if (t.grid[c].speed_mps != speed_mps) continue;
    s.grid.push_back(t.grid[c]);
    for (size_t p = 0; p < t.rows_per_cell(); ++p) s.rows.push_back(t.at(c, p));
    if (!t.ideal.empty()) s.ideal.push_back(t.ideal[c]);
  }
  return s;
}

}  // namespace

Standing standing_of(const EvalTable& t) {
  Standing s;
  s.ego = t.ego;
  for (const CellStats& r : t.rows) {
    s.episodes += r.episodes;
    s.collisions += r.collisions;
    s.stalls += r.stalls;
    s.traffic_collisions += r.traffic_collisions;
  }
  if (!t.ideal.empty()) {
    s.bound = 0;
    int64_t bounded = 0;
    for (size_t c = 0; c < t.grid.size(); ++c) {
      const CellBound b = cell_bound(t, c);
      s.bound += b.bound;
      bounded += b.collisions;
    }
    s.unbounded_collisions = s.collisions - bounded;
  }
  return s;
}

std::string standing_markdown(const Standing& mine, const std::vector<Standing>& others) {
  std::vector<std::vector<std::string>> rows;
  auto row = [&](const std::string& name, const Standing& s) {
    const std::string excess =
        s.bound >= 0 && mine.bound >= 0
            ? std::to_string(s.collisions - s.unbounded_collisions - mine.bound)
            : "-";
    rows.push_back({name, std::to_string(s.collisions),
                    std::to_string(s.stalls) + " (" + format::percent(s.stalls, s.episodes) + " %)",
                    excess});
  };
  row("**" + mine.ego + "**", mine);
  if (mine.bound >= 0) rows.push_back({"best achievable", std::to_string(mine.bound), "0", "0"});
  for (const Standing& o : others) row("`" + o.ego + "`", o);
  return markdown_table(
      {"controller", "collisions", "stalls", "collisions above the best achievable"}, rows);
}

std::string collisions_csv(const EvalTable& t) {
  std::string s = cell_header(t) +
                  "policy,episodes,collisions,front_collisions,stalls,"
                  "traffic_collisions,mean_accel,mean_decel,accel_steps,decel_steps\n";
  for (size_t c = 0; c < t.grid.size(); ++c) {
    const auto& cell = t.grid[c];
    for (size_t p = 0; p < t.rows_per_cell(); ++p) {
      const CellStats& r = t.at(c, p);
      s += cell_columns(t, cell) + t.row_name(p) + "," + std::to_string(r.episodes) + "," +
           std::to_string(r.collisions) + "," + std::to_string(r.front_collisions) + "," +
           std::to_string(r.stalls) + "," + std::to_string(r.traffic_collisions) + "," +
           format::number(r.mean_accel()) + "," + format::number(r.mean_decel()) + "," +
           std::to_string(r.accel_steps) + "," + std::to_string(r.decel_steps) + "\n";
    }
  }
  return s;
}

std::string bounds_csv(const EvalTable& t) {
  RM_ASSERT(t.ideal.size() == t.grid.size(), "bounds_csv needs the ideal verdicts");
  // a mix's own column: the fewest collisions in its episodes, under the bound that covers it
  std::string s = cell_header(t) + "cooperative,ego_vs_constant,ego_vs_random,";
  for (const auto& m : t.mixes) {
    s += std::string(evaluation::to_string(evaluation::mix_bound(m))) + ":" + m.name() + ",";
  }
  s += "episodes,best_achievable,collisions,excess\n";
  for (size_t c = 0; c < t.grid.size(); ++c) {
    const auto& cell = t.grid[c];
    const evaluation::CellIdeal& i = t.ideal[c];
    const CellBound b = cell_bound(t, c);
    s += cell_columns(t, cell) + std::to_string(int(i.cooperative)) + "," +
         std::to_string(int(i.ego_vs_constant)) + "," + std::to_string(i.ego_vs_random) + ",";
    for (int64_t m : i.mix_bound) s += std::to_string(m) + ",";
    s += std::to_string(b.episodes) + "," + std::to_string(b.bound) + "," +
         std::to_string(b.collisions) + "," + std::to_string(b.collisions - b.bound) + "\n";
  }
  return s;
}

std::string safety_csv(const EvalTable& t) {
  std::string s =
      cell_header(t) +
      "policy,episodes,merges,rss_violations_at_merge,"
      "mean_rss_violation_time_s,rss_min_margin_m,min_ttc_s,post_merge_collisions,"
      "shield_interventions,ssm_conflicts,ssm_min_ttc_s,ssm_max_drac_mps2,ssm_min_pet_s\n";
  auto finite = [](double v) { return std::isfinite(v) ? format::number(v) : std::string(); };
  // SUMO's SSM device's columns: empty where it was not on (test --ssm)
  auto ssm = [&](const CellStats& r) {
    if (!r.ssm) return std::string(",,,,");
    return "," + std::to_string(r.ssm_conflicts) + "," + finite(r.ssm_min_ttc_s) + "," +
           format::number(r.ssm_max_drac_mps2) + "," + finite(r.ssm_min_pet_s);
  };
  for (size_t c = 0; c < t.grid.size(); ++c) {
    const auto& cell = t.grid[c];
    for (size_t p = 0; p < t.rows_per_cell(); ++p) {
      const CellStats& r = t.at(c, p);
      s += cell_columns(t, cell) + t.row_name(p) + "," + std::to_string(r.episodes) + "," +
           std::to_string(r.merges) + "," + std::to_string(r.rss_violations) + "," +
           format::number(r.merges ? r.rss_violation_time_s / double(r.merges) : 0.0) + "," +
           finite(r.rss_min_margin_m) + "," + finite(r.min_ttc_s) + "," +
           std::to_string(r.post_merge_collisions) + "," + std::to_string(r.shield_interventions) +
           ssm(r) + "\n";
    }
  }
  return s;
}

std::string summary_json(const config::Config& config, const EvalTable& t,
                         const std::vector<Standing>& standing) {
  Totals all;
  std::map<std::string, Totals> per_policy;
  std::map<double, Totals> per_gap;
  for (size_t c = 0; c < t.grid.size(); ++c) {
    for (size_t p = 0; p < t.rows_per_cell(); ++p) {
      const CellStats& r = t.at(c, p);
      all.add(r);
      per_policy[t.row_name(p)].add(r);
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
  if (t.several_speeds()) j["grid"]["speeds_mps"] = t.speeds;
  json pols = json::array();
  for (auto p : t.policies) pols.push_back(config::to_string(p));
  j["policies"] = pols;
  if (!config.test.traffic_mixes.empty()) {
    // the mixes run, each with the bound that covers it (evaluation::MixBound)
    json mixes = json::array();
    for (const auto& m : t.mixes) {
      mixes.push_back({{"mix", m.name()},
                       {"bound", evaluation::to_string(evaluation::mix_bound(m))},
                       {"episodes_per_cell",
                        m.has(config::TrafficPolicy::kRandom) ? config.test.random_episodes : 1}});
    }
    j["mixes"] = mixes;
  }
  json skipped = json::array();
  for (const auto& s : t.skipped) {
    json sj = {{"policy", s.name()}, {"reason", s.reason}};
    skipped.push_back(sj);
  }
  j["skipped_policies"] = skipped;

  j["totals"] = all.to_json();
  j["collisions"] = all.collisions;
  j["stalls"] = all.stalls;
  j["traffic_collisions"] = all.traffic_collisions;
  j["front_collisions"] = all.front_collisions;
  j["uncensored_collision_rate"] = all.uncensored_rate();
  json safety = all.safety_json();
  safety["post_merge_s"] = config.test.post_merge_s;
  safety["rss"] = {{"rho_s", config.safety.rss_rho_s},
                   {"a_max_mps2", config.safety.rss_a_max_mps2},
                   {"b_min_mps2", config.safety.rss_b_min_mps2},
                   {"b_max_mps2", config.safety.rss_b_max_mps2}};
  json safety_gap = json::object();
  for (const auto& [gap, tot] : per_gap) safety_gap[format::number(gap)] = tot.safety_json();
  safety["per_gap"] = safety_gap;
  j["safety"] = safety;
  json pp = json::object();
  for (const auto& [name, tot] : per_policy) pp[name] = tot.to_json();
  j["per_policy"] = pp;
  json pg = json::object();
  for (const auto& [gap, tot] : per_gap) pg[format::number(gap)] = tot.to_json();
  j["per_gap"] = pg;
  if (t.several_speeds()) {
    // per speed: its totals, per policy, and (with ideal verdicts) the best achievable on its cells
    json ps = json::object();
    for (double v : t.speeds) {
      const EvalTable st = speed_table(t, v);
      Totals tot;
      std::map<std::string, Totals> pol;
      for (size_t c = 0; c < st.grid.size(); ++c) {
        for (size_t p = 0; p < st.rows_per_cell(); ++p) {
          tot.add(st.at(c, p));
          pol[st.row_name(p)].add(st.at(c, p));
        }
      }
      json sj = tot.to_json();
      sj["cells"] = st.grid.size();
      json pj = json::object();
      for (const auto& [name, x] : pol) pj[name] = x.to_json();
      sj["per_policy"] = pj;
      if (!st.ideal.empty()) {
        const int64_t bound = standing_of(st).bound;
        sj["best_achievable"] = bound;
        sj["excess"] = tot.collisions - bound;
      }
      ps[format::number(v)] = sj;
    }
    j["per_speed"] = ps;
  }

  // excess over the ideal tables (docs/model.md §8): controller collisions minus the ideal's, per
  // cell
  if (!t.ideal.empty()) {
    const IdealExcess x = ideal_excess(t);
    auto table_json = [](const Excess& sum, const std::map<double, Excess>& by_gap,
                         const char* against) {
      json tj = sum.to_json();
      json g = json::object();
      for (const auto& [gap, e] : by_gap) g[format::number(gap)] = e.to_json();
      tj["per_gap"] = g;
      tj["compared_with"] = against;
      return tj;
    };
    json ideal;
    ideal["cooperative"] =
        table_json(x.coop, x.coop_gap, "collisions over every policy's episodes");
    ideal["ego_vs_constant"] =
        x.has_constant ? table_json(x.evc, x.evc_gap, "collisions of the constant policy's episode")
                       : json(nullptr);
    ideal["ego_vs_random"] =
        x.has_random
            ? table_json(x.evr, x.evr_gap,
                         "collisions of the random policy's episodes, against the episodes "
                         "that no ego plan survives knowing the traffic's draws")
            : json(nullptr);
    ideal["best_achievable"] =
        table_json(x.best, x.best_gap,
                   "collisions over every policy's episodes, against the fewest any merge "
                   "controller can have: ego_vs_constant for constant traffic, ego_vs_random "
                   "for random traffic, cooperative for reactive traffic");
    if (!t.mixes.empty()) {
      // each mix's bound, summed over the cells, against its rows' collisions
      json mb = json::object();
      for (size_t m = 0; m < t.mixes.size(); ++m) {
        int64_t bound = 0, collisions = 0;
        for (size_t c = 0; c < t.grid.size(); ++c) {
          bound += t.ideal[c].mix_bound[m];
          collisions += t.at(c, t.policies.size() + m).collisions;
        }
        mb[t.mixes[m].name()] = {
            {"bound", evaluation::to_string(evaluation::mix_bound(t.mixes[m]))},
            {"best_achievable", bound},
            {"collisions", collisions},
            {"excess", collisions - bound}};
      }
      ideal["mixes"] = mb;
    }
    // policies no table bounds: their rows are in no excess above (n/a), rather than a number
    const auto unbounded = unbounded_policies(t);
    if (!unbounded.empty()) {
      json u = json::array();
      for (auto p : unbounded) u.push_back(config::to_string(p));
      ideal["not_covered"] = {
          {"policies", u},
          {"reason",
           "the ideal tables' kinematics do not model SUMO's own drivers (car-following, lane "
           "changes): no best achievable is known for these rows, which every excess leaves out"}};
    }
    j["ideal"] = ideal;
  } else {
    j["ideal"] = nullptr;
  }
  if (!standing.empty()) {
    json st = json::array();
    for (const Standing& s : standing) {
      st.push_back({{"ego", s.ego},
                    {"episodes", s.episodes},
                    {"collisions", s.collisions},
                    {"stalls", s.stalls},
                    {"traffic_collisions", s.traffic_collisions}});
    }
    j["standing"] = {{"best_achievable", standing_of(t).bound}, {"baselines", st}};
  }
  return j.dump(2) + "\n";
}

namespace {

// The safety section of tables.md: per gap, over every policy's episodes; headings at level `h`.
std::string safety_markdown(const config::Config& config, const EvalTable& t,
                            const std::string& h) {
  std::map<double, Totals> per_gap;
  Totals all;
  for (size_t c = 0; c < t.grid.size(); ++c) {
    for (size_t p = 0; p < t.rows_per_cell(); ++p) {
      per_gap[t.grid[c].gap_m].add(t.at(c, p));
      all.add(t.at(c, p));
    }
  }
  auto finite = [](double v) { return std::isfinite(v) ? format::fixed3(v) : std::string("-"); };
  std::vector<std::vector<std::string>> rows;
  auto row = [&](const std::string& name, const Totals& x) {
    rows.push_back({name, std::to_string(x.merges),
                    std::to_string(x.rss_violations) + " (" +
                        format::percent(x.rss_violations, x.merges) + " %)",
                    format::fixed3(x.merges ? x.rss_violation_time_s / double(x.merges) : 0.0),
                    finite(x.rss_min_margin_m), finite(x.min_ttc_s),
                    std::to_string(x.post_merge_collisions),
                    std::to_string(x.shield_interventions)});
    if (all.ssm) {
      rows.back().insert(rows.back().end(),
                         {std::to_string(x.ssm_conflicts), finite(x.ssm_min_ttc_s),
                          format::fixed3(x.ssm_max_drac_mps2), finite(x.ssm_min_pet_s)});
    }
  };
  for (const auto& [gap, x] : per_gap) row(format::number(gap), x);
  row("all", all);
  std::vector<std::string> header = {"gap (m)",
                                     "merges",
                                     "RSS violated at merge",
                                     "mean time in violation (s)",
                                     "min RSS margin (m)",
                                     "min TTC (s)",
                                     "post-merge collisions",
                                     "shield interventions"};
  if (all.ssm) {
    header.insert(header.end(),
                  {"SSM conflicts", "SSM min TTC (s)", "SSM max DRAC (m/s^2)", "SSM min PET (s)"});
  }
  std::ostringstream os;
  os << "\n"
     << h << " Safety at and after the merge\n\n"
     << "RSS (rho " << format::brief(config.safety.rss_rho_s) << " s, a_max "
     << format::brief(config.safety.rss_a_max_mps2) << ", b_min "
     << format::brief(config.safety.rss_b_min_mps2) << ", b_max "
     << format::brief(config.safety.rss_b_max_mps2)
     << " m/s^2) between the merged ego and its new leader and follower; post-merge horizon "
     << format::brief(config.test.post_merge_s)
     << " s. Merges: episodes in which the ego reached the traffic lane."
     << (all.ssm ? " SSM: SUMO's SSM device on the merge vehicles, over every episode (conflicts "
                   "are encounters crossing its thresholds)."
                 : "")
     << "\n\n"
     << markdown_table(header, rows);
  return os.str();
}

// The body of tables.md for the cells of `t`, headings at level `h` ("##"): the summary per
// policy and mix, the excess over the ideal tables, safety, and the collision tables per gap.
std::string tables_body(const config::Config& config, const EvalTable& t, const std::string& h) {
  const auto& test = config.test;
  std::ostringstream os;

  // the summary per policy
  std::vector<std::string> head{"policy",
                                "episodes",
                                "collisions",
                                "of them front merge",
                                "stalls",
                                "traffic collisions",
                                "collisions % (uncensored)",
                                "mean accel (m/s^2)",
                                "mean decel (m/s^2)",
                                "accel - decel steps"};
  std::vector<std::vector<std::string>> rows;
  auto summary_row = [&](const std::string& name, const Totals& tot) {
    const json j = tot.to_json();
    rows.push_back({name, std::to_string(tot.episodes), std::to_string(tot.collisions),
                    std::to_string(tot.front_collisions), std::to_string(tot.stalls),
                    std::to_string(tot.traffic_collisions),
                    format::percent(tot.collisions, tot.episodes - tot.traffic_collisions),
                    format::fixed3(j["mean_accel"].get<double>()),
                    format::fixed3(j["mean_decel"].get<double>()),
                    std::to_string(tot.accel_steps - tot.decel_steps)});
  };
  Totals all;
  for (size_t p = 0; p < t.rows_per_cell(); ++p) {
    Totals tot;
    for (size_t c = 0; c < t.grid.size(); ++c) tot.add(t.at(c, p));
    for (size_t c = 0; c < t.grid.size(); ++c) all.add(t.at(c, p));
    summary_row(t.row_name(p), tot);
  }
  summary_row("all", all);
  os << "\n"
     << h
     << " Summary\n\n"
        "Collisions are merge collisions: the ego's, or in the full scene the front merge "
        "vehicle's (same "
        "network), whose share has its own column. A collision among traffic alone ends the "
        "episode before "
        "the ego may have acted; the uncensored rate leaves those episodes out.\n\n"
     << markdown_table(head, rows);

  if (!t.ideal.empty()) {
    // excess per gap over each table: cells with excess (collisions above the table's)
    const IdealExcess x = ideal_excess(t);
    auto entry = [](const std::map<double, Excess>& by_gap, double gap) {
      const auto it = by_gap.find(gap);
      if (it == by_gap.end()) return std::string("-");
      return std::to_string(it->second.cells) + " (" + std::to_string(it->second.total) + ")";
    };
    std::vector<std::string> eh{"gap (m)",       "cooperative",     "ego_vs_constant",
                                "ego_vs_random", "best achievable", "unavoidable episodes"};
    std::vector<std::vector<std::string>> er;
    for (double gap : test.gaps_m) {
      const auto b = x.best_gap.find(gap);
      er.push_back({format::number(gap), entry(x.coop_gap, gap),
                    x.has_constant ? entry(x.evc_gap, gap) : "-",
                    x.has_random ? entry(x.evr_gap, gap) : "-", entry(x.best_gap, gap),
                    b == x.best_gap.end() ? "-" : std::to_string(b->second.unavoidable_episodes)});
    }
    std::string not_covered;
    for (auto p : unbounded_policies(t)) {
      not_covered += (not_covered.empty() ? "" : ", ") + std::string("`") +
                     std::string(config::to_string(p)) + "`";
    }
    if (!not_covered.empty()) {
      os << "\n> Best achievable: n/a for " << not_covered
         << " traffic. The ideal tables' kinematics do not model SUMO's own drivers "
            "(car-following, lane changes), so no bound is known there: the excess below, "
            "bounds.csv and the standing leave those rows out.\n";
    }
    os << "\n"
       << h
       << " Excess over the ideal tables\n\n"
          "Cells where the ego collided more often than the table allows, and (in brackets) the "
          "collisions "
          "above it. *best achievable* is the fewest collisions any merge controller can have: the "
          "ego_vs_constant table for constant traffic, ego_vs_random (the ego knowing each random "
          "episode's "
          "draws) for random traffic, the cooperative table for reactive traffic; its unavoidable "
          "episodes "
          "are the collisions no controller avoids.\n\n"
       << markdown_table(eh, er);
  }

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
      for (double d : test.differentials_m) header.push_back(format::number(d));
      std::vector<std::vector<std::string>> cells(nL, std::vector<std::string>(nd + 1, "-"));
      for (size_t i = 0; i < nL; ++i) cells[i][0] = format::number(test.ramp_lengths_m[i]);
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
        std::string v = format::percent(cc, ce);
        if (!t.ideal.empty()) {
          if (t.ideal[c].cooperative) {
            v = "**" + v + "**";
          } else if (t.ideal[c].ego_vs_constant) {
            v = "*" + v + "*";
          }
        }
        cells[i][k + 1] = v;
      }
      os << "\n"
         << h << "# gap " << format::number(gap) << " m: " << col << " collisions in " << eps
         << " episodes (" << format::percent(col, eps) << " %)\n\n"
         << markdown_table(header, cells);
    }
  };
  // the paper's policies mixed (the mixes have their own tables)
  std::vector<size_t> every(t.policies.size());
  for (size_t p = 0; p < every.size(); ++p) every[p] = p;
  os << safety_markdown(config, t, h);
  os << "\n" << h << " All policies mixed\n";
  gap_tables(every);
  for (size_t p = 0; p < t.rows_per_cell(); ++p) {
    os << "\n"
       << h << (p < t.policies.size() ? " Traffic policy " : " Traffic mix ") << t.row_name(p)
       << "\n";
    gap_tables({p});
  }
  return os.str();
}

}  // namespace

std::string tables_markdown(const config::Config& config, const EvalTable& t,
                            const std::vector<Standing>& standing) {
  std::ostringstream os;
  os << "# Standard test: ego `" << t.ego << "`\n\n"
     << "Scene `" << config::to_string(config.scene.kind) << "`, " << t.grid.size()
     << " cells, policies";
  for (auto p : t.policies) os << " " << config::to_string(p);
  if (!t.mixes.empty()) {
    os << ", mixes";
    for (const auto& m : t.mixes) os << " " << m.name();
  }
  if (t.several_speeds()) os << ", speeds " << format::join_numbers(t.speeds, ", ") << " m/s";
  os << ". Cells: collision frequency in % of the cell's episodes. Rows: ramp length L (m); "
        "columns: "
        "start differential d (m).\n";
  if (!t.mixes.empty()) {
    os << "\nMixes: the traffic vehicles take the names in turn, from the reference vehicle R "
          "downstream (R the first), repeating. Bound: ";
    for (size_t m = 0; m < t.mixes.size(); ++m) {
      os << (m ? "; " : "") << t.mixes[m].name() << ": "
         << (evaluation::mix_bound(t.mixes[m]) == evaluation::MixBound::kCooperative
                 ? "the cooperative table (its reactive traffic could make room)"
                 : "the per-episode search knowing the traffic's draws");
    }
    os << ".\n";
  }
  for (const auto& s : t.skipped) {
    os << "\n> Not run: " << s.name() << " traffic (" << s.reason << ").\n";
  }
  if (!t.ideal.empty()) {
    os << "\nMarks: **bold**: unavoidable in the cooperative ideal table; *italic*: unavoidable "
          "only against "
          "constant traffic (ego_vs_constant).\n";
  }

  if (!standing.empty()) {
    os << "\n## Where it stands\n\nThe same test for fixed egos against the same traffic, and the "
          "fewest collisions any "
          "merge controller can have (a controller that waits on the ramp buys few collisions with "
          "stalls).\n\n"
       << standing_markdown(standing_of(t), standing);
  }
  if (!t.several_speeds()) {
    os << tables_body(config, t, "##");
    return os.str();
  }

  // a speed axis: the speeds side by side, then each speed's tables
  std::vector<std::vector<std::string>> rows;
  for (double v : t.speeds) {
    const EvalTable st = speed_table(t, v);
    const Standing s = standing_of(st);
    rows.push_back({format::number(v), std::to_string(s.episodes), std::to_string(s.collisions),
                    std::to_string(s.stalls), std::to_string(s.traffic_collisions),
                    s.bound >= 0 ? std::to_string(s.bound) : "-",
                    s.bound >= 0 ? std::to_string(s.collisions - s.bound) : "-"});
  }
  os << "\n## Per speed\n\n"
     << markdown_table({"speed (m/s)", "episodes", "collisions", "stalls", "traffic collisions",
                        "best achievable", "collisions above it"},
                       rows);
  for (double v : t.speeds) {
    os << "\n## Speed " << format::number(v) << " m/s\n"
       << tables_body(config, speed_table(t, v), "###");
  }
  return os.str();
}

void write_test_report(const std::filesystem::path& dir, const config::Config& config,
                       const EvalTable& table, const std::vector<Standing>& standing) {
  write_file_atomic(dir / "collisions.csv", collisions_csv(table));
  write_file_atomic(dir / "summary.json", summary_json(config, table, standing));
  write_file_atomic(dir / "tables.md", tables_markdown(config, table, standing));
  write_file_atomic(dir / "safety.csv", safety_csv(table));
  if (!table.ideal.empty()) write_file_atomic(dir / "bounds.csv", bounds_csv(table));
}

}  // namespace rampmerge::report
