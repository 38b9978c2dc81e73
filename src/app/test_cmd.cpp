#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "evaluation/ego_spec.hpp"
#include "evaluation/standard_test.hpp"
#include "evaluation/workers.hpp"
#include "rampmerge/version.hpp"
#include "scenario/geometry.hpp"
#include "replay/capture_observer.hpp"
#include "report/test_report.hpp"

namespace rampmerge::app {

namespace {

struct TestArgs {
  std::string config;
  std::string ego;
  std::string out;
  int jobs = 1;
  std::string traffic_checkpoint;
  std::string shard;       // hidden: "i/N", this process is worker i of N
  std::string shard_file;  // hidden: where the worker writes its results
  std::string capture;     // capture colliding episodes (every one with capture_all) here
  bool capture_all = false;
  bool no_fcd = false;
};

// The capture observer of a process that runs episodes, if --capture was given.
std::unique_ptr<replay::CaptureObserver> make_capture(const TestArgs& a, env::MergeEnv& env) {
  if (a.capture.empty()) return nullptr;
  return std::make_unique<replay::CaptureObserver>(
      replay::CaptureOptions{.dir = a.capture,
                             .keep = a.capture_all ? replay::Keep::kAll : replay::Keep::kCollisions,
                             .source = "test",
                             .fcd = !a.no_fcd,
                             .rampmerge_bin = {}},
      env);
}

// The hook that arms the observer for every episode of the test.
evaluation::StandardTest::EpisodeHook capture_hook(replay::CaptureObserver* c) {
  if (!c) return {};
  return [c](const scenario::GridCell& cell, config::TrafficPolicy p, int e, uint64_t seed) -> env::StepObserver* {
    c->next_episode(replay::test_capture_name(cell, p, e), seed);
    return c;
  };
}

// Waits for the FCD helper. Throws: CaptureError if some FCD could not be written.
void finish_capture(replay::CaptureObserver* c, const std::string& dir) {
  if (c && c->finish() != 0) {
    throw CaptureError("the FCD helper failed for some captures in '" + dir + "' (see above)");
  }
}

// Parses "i/N" with 0 <= i < N.
std::pair<int, int> parse_shard(const std::string& s) {
  int i = -1, n = -1;
  char extra = 0;
  if (std::sscanf(s.c_str(), "%d/%d%c", &i, &n, &extra) != 2 || n < 1 || i < 0 || i >= n) {
    throw ConfigError("--shard '" + s + "': expected i/N with 0 <= i < N");
  }
  return {i, n};
}

int run_test(const TestArgs& a) {
  const config::Config cfg = load(a.config, std::nullopt);
  const evaluation::EgoSpec ego = evaluation::EgoSpec::parse(a.ego);
  std::optional<std::filesystem::path> traffic_ckpt;
  if (!a.traffic_checkpoint.empty()) traffic_ckpt = a.traffic_checkpoint;
  evaluation::StandardTest test(cfg, ego, traffic_ckpt);
  const size_t n_cells = test.grid().size();

  // a worker: its share of the cells in its own SUMO, results to the shard file
  if (!a.shard.empty()) {
    if (a.shard_file.empty()) throw ConfigError("--shard needs --shard-file");
    const auto [index, count] = parse_shard(a.shard);
    World world = make_world(cfg);
    auto capture = make_capture(a, *world.env);
    const auto results = test.run(
        *world.env, evaluation::shard_cells(n_cells, index, count),
        [] {
          const char dot = '.';
          if (::write(1, &dot, 1) < 0) {}  // progress for the parent; it may have gone away
        },
        capture_hook(capture.get()));
    finish_capture(capture.get(), a.capture);
    write_file_atomic(a.shard_file, evaluation::serialize(results));
    return 0;
  }

  for (const auto& s : test.skipped()) {
    spdlog::warn("test: {} traffic skipped: {}", config::to_string(s.policy), s.reason);
  }
  const int jobs = std::max(1, std::min<int>(a.jobs, int(n_cells)));
  spdlog::info("test: ego {} on {} cells of {}, policies {}, {} job{}", ego.text(), n_cells,
               config::to_string(cfg.scene.kind), [&] {
                 std::string s;
                 for (auto p : test.policies()) s += (s.empty() ? "" : ",") + std::string(config::to_string(p));
                 return s;
               }(), jobs, jobs == 1 ? "" : "s");

  evaluation::EvalTable table = test.empty_table();
  Progress progress("test", int64_t(n_cells), cfg.train.progress_interval_s);
  std::string sumo_version;
  if (jobs == 1) {
    World world = make_world(cfg);
    sumo_version = sumo::SumoSession::version();
    auto capture = make_capture(a, *world.env);
    int64_t done = 0;
    const auto results = test.run(*world.env, evaluation::shard_cells(n_cells, 0, 1),
                                  [&] { progress.update(++done, ""); }, capture_hook(capture.get()));
    finish_capture(capture.get(), a.capture);
    evaluation::assemble(table, {results});
  } else {
    // one worker process per job, each with its own libsumo; this process starts no SUMO, but
    // checks the network folder first so that a bad one is reported once
    scenario::load_geometry(cfg.scene.network_dir);
    std::filesystem::create_directories(a.out);
    std::vector<std::vector<std::string>> argv;
    std::vector<std::filesystem::path> files;
    for (int i = 0; i < jobs; ++i) {
      files.push_back(std::filesystem::path(a.out) /
                      (".shard-" + std::to_string(i) + "-of-" + std::to_string(jobs) + ".txt"));
      std::vector<std::string> w{"test", "--config", a.config, "--ego", a.ego, "--out", a.out,
                                 "--shard", std::to_string(i) + "/" + std::to_string(jobs),
                                 "--shard-file", files.back().string()};
      if (!a.traffic_checkpoint.empty()) {
        w.push_back("--traffic-checkpoint");
        w.push_back(a.traffic_checkpoint);
      }
      if (!a.capture.empty()) w.insert(w.end(), {"--capture", a.capture});
      if (a.capture_all) w.push_back("--capture-all");
      if (a.no_fcd) w.push_back("--no-fcd");
      argv.push_back(w);
    }
    std::vector<evaluation::ShardResults> shards;
    try {
      evaluation::run_workers(argv, [&](int64_t done) { progress.update(done, ""); });
      for (const auto& f : files) shards.push_back(evaluation::parse_shard(read_file(f), f.string()));
    } catch (...) {
      progress.finish();
      for (const auto& f : files) std::filesystem::remove(f);
      throw;
    }
    for (const auto& f : files) std::filesystem::remove(f);
    evaluation::assemble(table, shards);
  }
  progress.finish();
  const double wall = progress.elapsed_s();

  report::write_test_report(a.out, cfg, table);
  // run facts that differ between runs of the same test stay out of the results files
  const nlohmann::json run = {{"command", "test"}, {"ego", ego.text()}, {"jobs", jobs}, {"wall_s", wall},
                              {"rampmerge", std::string(kVersion) + " (" + kGitSha + ")"},
                              {"sumo", sumo_version.empty() ? nlohmann::json(nullptr) : nlohmann::json(sumo_version)}};
  write_file_atomic(std::filesystem::path(a.out) / "run.json", run.dump(2) + "\n");

  int64_t episodes = 0, collisions = 0, stalls = 0, traffic = 0;
  for (const auto& r : table.rows) {
    episodes += r.episodes;
    collisions += r.collisions;
    stalls += r.stalls;
    traffic += r.traffic_collisions;
  }
  std::printf("%zu cells, %lld episodes in %.2f s: %lld collisions, %lld stalls, %lld traffic collisions\n",
              n_cells, static_cast<long long>(episodes), wall, static_cast<long long>(collisions),
              static_cast<long long>(stalls), static_cast<long long>(traffic));
  std::printf("wrote %s\n", (std::filesystem::path(a.out) / "summary.json").c_str());
  return 0;
}

}  // namespace

void add_test(CLI::App& app, std::function<int()>& run) {
  auto a = std::make_shared<TestArgs>();
  CLI::App* cmd = app.add_subcommand(
      "test",
      "Run the standard test (SPEC section 8): every grid cell under each traffic policy in SUMO; writes "
      "DIR/collisions.csv, DIR/summary.json, DIR/tables.md, DIR/bounds.csv (and DIR/run.json)");
  cmd->add_option("--config", a->config, "Config file (TOML), e.g. configs/three_vehicle.toml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--ego", a->ego,
                  "Merge controller: constant | accel | brake | random | checkpoint:PATH, or ideal (the oracle's plans: "
                  "the best possible, knowing each random episode's draws)")
      ->required();
  cmd->add_option("--out", a->out, "Output folder (created if missing)")->required();
  cmd->add_option("--jobs", a->jobs, "Worker processes, one SUMO each; results do not depend on it")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--traffic-checkpoint", a->traffic_checkpoint,
                  "Checkpoint whose traffic network drives reactive traffic (without it, and with a fixed "
                  "ego, reactive traffic is skipped)");
  cmd->add_option("--capture", a->capture,
                  "Capture the episodes that end in a collision into this folder (see rampmerge replay)");
  cmd->add_flag("--capture-all", a->capture_all, "With --capture: capture every episode");
  cmd->add_flag("--no-fcd", a->no_fcd, "With --capture: skip SUMO's FCD output beside each capture");
  cmd->add_option("--shard", a->shard, "internal: run as worker i of N")->group("");
  cmd->add_option("--shard-file", a->shard_file, "internal: the worker's results file")->group("");
  cmd->callback([&run, a] { run = [a] { return run_test(*a); }; });
}

}  // namespace rampmerge::app
