#include "evaluation/test_run.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <unordered_map>

#include "core/error.hpp"
#include "core/format.hpp"
#include "env/world.hpp"
#include "evaluation/workers.hpp"
#include "scenario/geometry.hpp"

namespace rampmerge::evaluation {

void fold_ssm(ShardResults& shard, const std::vector<sumo::SsmConflict>& conflicts) {
  std::unordered_map<std::string, size_t> row_of;
  for (size_t i = 0; i < shard.merge_vehicles.size(); ++i) {
    for (const std::string& id : shard.merge_vehicles[i]) row_of[id] = i;
  }
  for (CellStats& r : shard.rows) r.ssm = true;
  for (const sumo::SsmConflict& c : conflicts) {
    const auto it = row_of.find(c.ego);
    if (it == row_of.end() || it->second >= shard.rows.size()) continue;
    CellStats& r = shard.rows[it->second];
    ++r.ssm_conflicts;
    r.ssm_min_ttc_s = std::min(r.ssm_min_ttc_s, c.min_ttc_s);
    r.ssm_max_drac_mps2 = std::max(r.ssm_max_drac_mps2, c.max_drac_mps2);
    r.ssm_min_pet_s = std::min(r.ssm_min_pet_s, c.pet_s);
  }
}

sumo::SessionOptions ssm_session(const config::Config& config, const std::filesystem::path& file) {
  sumo::SessionOptions o;
  o.ssm = {file, config.safety.ssm_ttc_s, config.safety.ssm_drac_mps2, config.safety.ssm_pet_s,
           config.safety.ssm_range_m};
  return o;
}

void fold_ssm_file(ShardResults& shard, const std::filesystem::path& file) {
  fold_ssm(shard, sumo::read_ssm_output(file));
  std::error_code ec;
  std::filesystem::remove(file, ec);
}

EvalTable run_test(const config::Config& config, const TestRun& run,
                   const std::function<void(int64_t)>& on_progress, std::string* sumo_version) {
  StandardTest test(config, run.ego, run.traffic_checkpoint);
  test.set_rss_shield(run.rss_shield);
  test.set_rss_evaluation(run.rss_evaluation);
  const size_t n_cells = test.grid().size();
  for (const auto& s : test.skipped()) {
    if (run.ranks && !run.ranks->root()) break;  // rank 0 says it
    spdlog::warn("test: {} traffic skipped: {}", s.name(), s.reason);
  }
  const int ranks = run.ranks ? run.ranks->size() : 1;
  if (ranks > 1 && run.jobs > 1)
    throw ConfigError("test: --jobs " + std::to_string(run.jobs) +
                      " under mpirun; give each rank one SUMO (--jobs 1) and use more ranks");
  const int jobs = std::max(1, std::min<int>(run.jobs, int(n_cells)));
  std::vector<std::string> policies;
  for (auto p : test.policies()) policies.emplace_back(config::to_string(p));
  for (const auto& m : test.mixes()) policies.push_back(m.name());
  spdlog::info("test: ego {} on {} cells of {}, policies {}, {} {}{}", run.ego.text(), n_cells,
               config::to_string(config.scene.kind), format::join(policies, ","),
               ranks > 1 ? ranks : jobs, ranks > 1 ? "rank" : "job",
               std::max(ranks, jobs) == 1 ? "" : "s");

  EvalTable table = test.empty_table();
  if (ranks > 1 || jobs == 1) {
    // in this process: every cell, or under MPI this rank's share as worker `rank` of `ranks`
    // would run it, rank 0 assembling them all
    const int index = ranks > 1 ? run.ranks->rank() : 0;
    const auto ssm_file = run.scratch_dir / ("ssm." + std::to_string(index) + ".xml");
    if (run.ssm && !run.scratch_dir.empty()) std::filesystem::create_directories(run.scratch_dir);
    env::World world =
        env::make_world(config, run.ssm ? ssm_session(config, ssm_file) : sumo::SessionOptions{});
    if (sumo_version) *sumo_version = sumo::SumoSession::version();
    const auto hook = run.arm ? run.arm(*world.env) : StandardTest::EpisodeHook{};
    int64_t done = 0;
    ShardResults mine = test.run(
        *world.env, shard_cells(n_cells, index, ranks),
        [&] {
          if (on_progress) on_progress(++done);
        },
        hook);
    if (run.ssm) {
      world.close();  // SUMO writes the SSM output as it closes
      fold_ssm_file(mine, ssm_file);
    }
    if (ranks == 1) {
      assemble(table, {std::move(mine)});
      return table;
    }
    const auto all = run.ranks->gather(serialize(mine));
    if (!run.ranks->root()) return table;
    std::vector<ShardResults> shards;
    for (int i = 0; i < ranks; ++i) {
      shards.push_back(parse_shard(all[size_t(i)], "results of " + std::to_string(i) + " of " +
                                                       std::to_string(ranks) + " ranks"));
    }
    assemble(table, shards);
    return table;
  }
  // this process starts no SUMO, but checks the network folder first so that a bad one is
  // reported once, not by every worker
  scenario::load_geometry(config.scene.network_dir);
  std::vector<std::string> worker_args = run.worker_args;
  if (run.rss_shield) worker_args.insert(worker_args.end(), {"--shield", "rss"});
  if (run.ssm) worker_args.push_back("--ssm");
  if (!run.rss_evaluation) worker_args.push_back("--no-rss-evaluation");
  const WorkerTest w{run.config_file, run.ego.text(), run.traffic_checkpoint, worker_args,
                     run.scratch_dir};
  assemble(table, run_test_workers(w, jobs, on_progress));
  return table;
}

}  // namespace rampmerge::evaluation
