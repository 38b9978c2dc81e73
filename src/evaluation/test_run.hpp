#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "dist/ranks.hpp"
#include "env/merge_env.hpp"
#include "evaluation/ego_spec.hpp"
#include "evaluation/eval_table.hpp"
#include "evaluation/standard_test.hpp"
#include "sumo/session.hpp"
#include "sumo/ssm.hpp"

namespace rampmerge::evaluation {

// How one standard test runs: in this process with its own SUMO (jobs 1), split over `jobs`
// worker processes (`rampmerge test` in its hidden --shard mode, one SUMO each), or split over
// the ranks of an MPI job (each rank its share of the cells in its own SUMO; rank 0 gathers). The
// results do not depend on how.
struct TestRun {
  std::filesystem::path config_file;  // the config as a file, for the workers
  EgoSpec ego;
  std::optional<std::filesystem::path> traffic_checkpoint;
  int jobs = 1;
  bool rss_shield = false;               // the ego acts through the RSS shield (--shield rss)
  bool ssm = false;                      // SUMO's SSM device on the merge vehicles (--ssm)
  std::filesystem::path scratch_dir;     // where the workers' shard files go
  std::vector<std::string> worker_args;  // more arguments for every worker (captures)
  // In this process: the observer hook of every episode (captures), made once SUMO runs.
  std::function<StandardTest::EpisodeHook(env::MergeEnv&)> arm;
  // The job's ranks when it runs under mpirun (every rank calls run_test), else nullptr.
  const dist::Ranks* ranks = nullptr;
  // The safety figures measured [on]; off only to time what they cost (bench/safety).
  bool rss_evaluation = true;
};

// Folds SUMO's SSM conflicts into the rows whose merge vehicles they belong to (ShardResults::
// merge_vehicles), and marks every row measured. Conflicts of other vehicles are ignored.
void fold_ssm(ShardResults& shard, const std::vector<sumo::SsmConflict>& conflicts);

// SUMO's options for a test with SUMO's SSM device writing to `file` (safety.ssm_* thresholds).
sumo::SessionOptions ssm_session(const config::Config& config, const std::filesystem::path& file);

// Folds the SSM output `file` of a SUMO that has closed into `shard`, then removes the file.
// Throws: IoError naming the file.
void fold_ssm_file(ShardResults& shard, const std::filesystem::path& file);

// Runs the test of `config` (read from run.config_file) and returns its table (under MPI: on rank
// 0; the others get an empty one); `on_progress` gets the cells done so far (by this rank). Sets
// *sumo_version when this process ran SUMO. Throws: ConfigError, CheckpointError, SumoError, Error
// (a worker failed).
EvalTable run_test(const config::Config& config, const TestRun& run,
                   const std::function<void(int64_t)>& on_progress,
                   std::string* sumo_version = nullptr);

}  // namespace rampmerge::evaluation
