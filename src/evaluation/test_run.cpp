#include "evaluation/test_run.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "core/format.hpp"
#include "env/world.hpp"
#include "evaluation/workers.hpp"
#include "scenario/geometry.hpp"

namespace rampmerge::evaluation {

EvalTable run_test(const config::Config& config, const TestRun& run,
                   const std::function<void(int64_t)>& on_progress, std::string* sumo_version) {
  StandardTest test(config, run.ego, run.traffic_checkpoint);
  const size_t n_cells = test.grid().size();
  for (const auto& s : test.skipped()) {
    spdlog::warn("test: {} traffic skipped: {}", config::to_string(s.policy), s.reason);
  }
  const int jobs = std::max(1, std::min<int>(run.jobs, int(n_cells)));
  std::vector<std::string> policies;
  for (auto p : test.policies()) policies.emplace_back(config::to_string(p));
  spdlog::info("test: ego {} on {} cells of {}, policies {}, {} job{}", run.ego.text(), n_cells,
               config::to_string(config.scene.kind), format::join(policies, ","), jobs,
               jobs == 1 ? "" : "s");

  EvalTable table = test.empty_table();
  if (jobs == 1) {
    env::World world = env::make_world(config);
    if (sumo_version) *sumo_version = sumo::SumoSession::version();
    const auto hook = run.arm ? run.arm(*world.env) : StandardTest::EpisodeHook{};
    int64_t done = 0;
    assemble(table, {test.run(
                        *world.env, shard_cells(n_cells, 0, 1),
                        [&] {
                          if (on_progress) on_progress(++done);
                        },
                        hook)});
    return table;
  }
  // this process starts no SUMO, but checks the network folder first so that a bad one is
  // reported once, not by every worker
  scenario::load_geometry(config.scene.network_dir);
  const WorkerTest w{run.config_file, run.ego.text(), run.traffic_checkpoint, run.worker_args,
                     run.scratch_dir};
  assemble(table, run_test_workers(w, jobs, on_progress));
  return table;
}

}  // namespace rampmerge::evaluation
