#include "evaluation/test_run.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "core/error.hpp"
#include "core/format.hpp"
#include "env/world.hpp"
#include "evaluation/workers.hpp"
#include "scenario/geometry.hpp"

namespace rampmerge::evaluation {

EvalTable run_test(const config::Config& config, const TestRun& run,
                   const std::function<void(int64_t)>& on_progress, std::string* sumo_version) {
  StandardTest test(config, run.ego, run.traffic_checkpoint);
  test.set_rss_shield(run.rss_shield);
  const size_t n_cells = test.grid().size();
  for (const auto& s : test.skipped()) {
    if (run.ranks && !run.ranks->root()) break;  // rank 0 says it
    spdlog::warn("test: {} traffic skipped: {}", config::to_string(s.policy), s.reason);
  }
  const int ranks = run.ranks ? run.ranks->size() : 1;
  if (ranks > 1 && run.jobs > 1)
    throw ConfigError("test: --jobs " + std::to_string(run.jobs) +
                      " under mpirun; give each rank one SUMO (--jobs 1) and use more ranks");
  const int jobs = std::max(1, std::min<int>(run.jobs, int(n_cells)));
  std::vector<std::string> policies;
  for (auto p : test.policies()) policies.emplace_back(config::to_string(p));
  spdlog::info("test: ego {} on {} cells of {}, policies {}, {} {}{}", run.ego.text(), n_cells,
               config::to_string(config.scene.kind), format::join(policies, ","),
               ranks > 1 ? ranks : jobs, ranks > 1 ? "rank" : "job",
               std::max(ranks, jobs) == 1 ? "" : "s");

  EvalTable table = test.empty_table();
  if (ranks > 1 || jobs == 1) {
    // in this process: every cell, or under MPI this rank's share as worker `rank` of `ranks`
    // would run it, rank 0 assembling them all
    const int index = ranks > 1 ? run.ranks->rank() : 0;
    env::World world = env::make_world(config);
    if (sumo_version) *sumo_version = sumo::SumoSession::version();
    const auto hook = run.arm ? run.arm(*world.env) : StandardTest::EpisodeHook{};
    int64_t done = 0;
    ShardResults mine = test.run(
        *world.env, shard_cells(n_cells, index, ranks),
        [&] {
          if (on_progress) on_progress(++done);
        },
        hook);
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
  const WorkerTest w{run.config_file, run.ego.text(), run.traffic_checkpoint, worker_args,
                     run.scratch_dir};
  assemble(table, run_test_workers(w, jobs, on_progress));
  return table;
}

}  // namespace rampmerge::evaluation
