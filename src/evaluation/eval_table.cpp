#include "evaluation/eval_table.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <utility>

#include "core/assert.hpp"
#include "core/error.hpp"
#include "core/format.hpp"

namespace rampmerge::evaluation {

std::optional<int64_t> best_achievable(const CellIdeal& ideal, TrafficPolicy p, int64_t episodes) {
  switch (p) {
    case TrafficPolicy::kConstant: return ideal.ego_vs_constant ? episodes : 0;
    case TrafficPolicy::kRandom: return ideal.ego_vs_random;
    case TrafficPolicy::kReactive: return ideal.cooperative ? episodes : 0;
    case TrafficPolicy::kSumo: return std::nullopt;
  }
  return std::nullopt;
}

std::optional<int64_t> best_achievable(const CellIdeal& ideal, const CellStats& row) {
  if (row.mix < 0) return best_achievable(ideal, row.policy, row.episodes);
  RM_ASSERT(size_t(row.mix) < ideal.mix_bound.size(), "a mix row without its bound");
  return ideal.mix_bound[size_t(row.mix)];
}

MixBound mix_bound(const config::TrafficMix& mix) {
  return mix.has(TrafficPolicy::kReactive) ? MixBound::kCooperative : MixBound::kPerEpisode;
}

std::string_view to_string(MixBound b) {
  return b == MixBound::kCooperative ? "cooperative" : "per_episode";
}

std::string EvalTable::row_name(size_t i) const {
  return i < policies.size() ? std::string(config::to_string(policies[i]))
                             : mixes.at(i - policies.size()).name();
}

std::string EvalTable::row_name(const CellStats& r) const {
  return r.mix < 0 ? std::string(config::to_string(r.policy)) : mixes.at(size_t(r.mix)).name();
}

std::string serialize(const ShardResults& shard) {
  std::ostringstream os;
  os << "rampmerge-shard 6\n";
  for (const CellIdeal& c : shard.ideal) {
    os << "ideal " << c.cell << " " << int(c.cooperative) << " " << int(c.ego_vs_constant) << " "
       << c.ego_vs_random << " " << c.mix_bound.size();
    for (int64_t b : c.mix_bound) os << " " << b;
    os << "\n";
  }
  for (const CellStats& r : shard.rows) {
    os << "row " << r.cell << " " << config::to_string(r.policy) << " " << r.mix << " "
       << r.episodes << " " << r.collisions << " " << r.front_collisions << " " << r.stalls << " "
       << r.traffic_collisions << " " << r.successes << " " << r.steps << " " << r.accel_steps
       << " " << r.decel_steps << " " << format::hex(r.accel_sum) << " " << format::hex(r.decel_sum)
       << " " << r.post_merge_collisions << " " << r.merges << " " << r.rss_violations << " "
       << format::hex(r.rss_violation_time_s) << " " << format::hex(r.rss_min_margin_m) << " "
       << format::hex(r.min_ttc_s) << " " << r.shield_interventions << " " << int(r.ssm) << " "
       << r.ssm_conflicts << " " << format::hex(r.ssm_min_ttc_s) << " "
       << format::hex(r.ssm_max_drac_mps2) << " " << format::hex(r.ssm_min_pet_s) << "\n";
  }
  os << "end\n";
  return os.str();
}

ShardResults parse_shard(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  auto fail = [&](const std::string& why) {
    throw IoError(source + ":" + std::to_string(lineno) + ": " + why);
  };
  ShardResults out;
  bool ended = false;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (lineno == 1) {
      int version = 0;
      ls >> version;
      if (tag != "rampmerge-shard" || version != 6) fail("not a shard results file of this build");
      continue;
    }
    if (tag == "end") {
      ended = true;
      break;
    }
    if (tag == "ideal") {
      CellIdeal c;
      int coop = -1, evc = -1;
      size_t n_mix = 0;
      ls >> c.cell >> coop >> evc >> c.ego_vs_random >> n_mix;
      auto flag = [](int v) { return v == 0 || v == 1; };
      if (!ls || !flag(coop) || !flag(evc) || c.ego_vs_random < 0 || n_mix > 1000)
        fail("malformed ideal line");
      c.mix_bound.assign(n_mix, -1);
      for (int64_t& b : c.mix_bound) ls >> b;
      if (!ls ||
          std::any_of(c.mix_bound.begin(), c.mix_bound.end(), [](int64_t b) { return b < 0; }))
        fail("malformed ideal line");
      c.cooperative = coop == 1;
      c.ego_vs_constant = evc == 1;
      out.ideal.push_back(c);
    } else if (tag == "row") {
      CellStats r;
      std::string policy, a, d, vt, mm, ttc, sttc, sdrac, spet;
      int ssm = -1;
      ls >> r.cell >> policy >> r.mix >> r.episodes >> r.collisions >> r.front_collisions >>
          r.stalls >> r.traffic_collisions >> r.successes >> r.steps >> r.accel_steps >>
          r.decel_steps >> a >> d >> r.post_merge_collisions >> r.merges >> r.rss_violations >>
          vt >> mm >> ttc >> r.shield_interventions >> ssm >> r.ssm_conflicts >> sttc >> sdrac >>
          spet;
      if (!ls || (ssm != 0 && ssm != 1) || r.mix < -1) fail("malformed row line");
      r.ssm = ssm == 1;
      const auto p = config::kTrafficPolicyNames.parse(policy);
      if (!p) fail("unknown policy '" + policy + "'");
      r.policy = *p;
      char* end = nullptr;
      r.accel_sum = std::strtod(a.c_str(), &end);
      if (*end != '\0') fail("bad number '" + a + "'");
      for (auto [field, value] :
           {std::pair{&d, &r.decel_sum}, std::pair{&vt, &r.rss_violation_time_s},
            std::pair{&mm, &r.rss_min_margin_m}, std::pair{&ttc, &r.min_ttc_s},
            std::pair{&sttc, &r.ssm_min_ttc_s}, std::pair{&sdrac, &r.ssm_max_drac_mps2},
            std::pair{&spet, &r.ssm_min_pet_s}}) {
        *value = std::strtod(field->c_str(), &end);
        if (*end != '\0') fail("bad number '" + *field + "'");
      }
      out.rows.push_back(r);
    } else {
      fail("unknown line '" + line + "'");
    }
  }
  if (!ended) fail("truncated (no 'end' line)");
  return out;
}

void assemble(EvalTable& table, const std::vector<ShardResults>& shards) {
  const size_t n_cells = table.grid.size();
  const size_t n_pol = table.policies.size();
  const size_t n_row = table.rows_per_cell();
  std::vector<CellStats> rows(n_cells * n_row);
  std::vector<char> seen(rows.size(), 0);
  std::vector<CellIdeal> ideal(n_cells);
  std::vector<char> ideal_seen(n_cells, 0);
  size_t n_ideal = 0;
  for (const ShardResults& s : shards) {
    for (const CellStats& r : s.rows) {
      size_t p = 0;
      if (r.mix < 0) {
        while (p < n_pol && table.policies[p] != r.policy) ++p;
      } else {
        p = size_t(r.mix) < table.mixes.size() ? n_pol + size_t(r.mix) : n_row;
      }
      if (r.cell < 0 || size_t(r.cell) >= n_cells || p >= n_row || (r.mix < 0 && p == n_pol)) {
        throw Error("shard results: row for cell " + std::to_string(r.cell) + ", traffic " +
                    (r.mix < 0 || size_t(r.mix) < table.mixes.size()
                         ? table.row_name(r)
                         : "mix " + std::to_string(r.mix)) +
                    " is not part of this test");
      }
      const size_t i = size_t(r.cell) * n_row + p;
      if (seen[i]) throw Error("shard results: cell " + std::to_string(r.cell) + " given twice");
      seen[i] = 1;
      rows[i] = r;
    }
    for (const CellIdeal& c : s.ideal) {
      if (c.cell < 0 || size_t(c.cell) >= n_cells || ideal_seen[size_t(c.cell)] ||
          c.mix_bound.size() != table.mixes.size()) {
        throw Error("shard results: ideal verdict for cell " + std::to_string(c.cell) +
                    " is out of range or twice");
      }
      ideal_seen[size_t(c.cell)] = 1;
      ideal[size_t(c.cell)] = c;
      ++n_ideal;
    }
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!seen[i]) throw Error("shard results: no row for cell " + std::to_string(i / n_row));
  }
  if (n_ideal != 0 && n_ideal != n_cells)
    throw Error("shard results: ideal verdicts for only some cells");
  table.rows = std::move(rows);
  table.ideal = n_ideal ? std::move(ideal) : std::vector<CellIdeal>{};
}

std::vector<size_t> shard_cells(size_t grid_size, int index, int count) {
  RM_ASSERT(count >= 1 && index >= 0 && index < count, "shard index out of range");
  std::vector<size_t> cells;
  for (size_t c = size_t(index); c < grid_size; c += size_t(count)) cells.push_back(c);
  return cells;
}

}  // namespace rampmerge::evaluation
