#include <spdlog/spdlog.h>
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "evaluation/ego_spec.hpp"
#include "evaluation/standard_test.hpp"
#include "evaluation/test_run.hpp"
#include "evaluation/workers.hpp"
#include "rampmerge/version.hpp"
#include "replay/capture_observer.hpp"
#include "report/test_report.hpp"
#include "scenario/geometry.hpp"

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
  std::vector<std::string> baselines;  // fixed egos tested beside, for the standing table
  std::string shield = "none";         // "rss": the ego acts through the RSS shield
  bool ssm = false;                    // SUMO's SSM device on the merge vehicles
  std::vector<std::string> sets;       // --set table.key=value over the config file
  bool no_rss_evaluation = false;      // hidden: skip the safety figures (bench/safety times it)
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
// A grid with several speeds names the speed too.
evaluation::StandardTest::EpisodeHook capture_hook(replay::CaptureObserver* c,
                                                   const config::Config& cfg) {
  if (!c) return {};
  const bool with_speed = cfg.test.speeds_mps.size() > 1;
  return [c, with_speed](const scenario::GridCell& cell, const std::string& traffic, int e,
                         uint64_t seed) -> env::StepObserver* {
    c->next_episode(replay::test_capture_name(cell, traffic, e, with_speed), seed);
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

// The test of `ego` (captures for the ego's own test only), with a progress line.
evaluation::EvalTable run_table(const config::Config& cfg, const TestArgs& a,
                                const evaluation::EgoSpec& ego, const std::string& traffic,
                                bool capture, std::string& sumo_version, const dist::Ranks& ranks) {
  evaluation::TestRun run{a.config, ego,   std::nullopt, a.jobs, a.shield == "rss",
                          a.ssm,    a.out, {},           {},     &ranks};
  if (!traffic.empty()) run.traffic_checkpoint = traffic;
  for (const auto& s : a.sets) run.worker_args.insert(run.worker_args.end(), {"--set", s});
  run.rss_evaluation = !a.no_rss_evaluation;
  std::unique_ptr<replay::CaptureObserver> observer;
  if (capture && !a.capture.empty()) {
    run.worker_args.insert(run.worker_args.end(), {"--capture", a.capture});
    if (a.capture_all) run.worker_args.push_back("--capture-all");
    if (a.no_fcd) run.worker_args.push_back("--no-fcd");
    run.arm = [&](env::MergeEnv& env) {
      observer = make_capture(a, env);
      return capture_hook(observer.get(), cfg);
    };
  }
  Progress progress("test", int64_t(scenario::test_grid(cfg.test).size()),
                    cfg.train.progress_interval_s);
  auto table = evaluation::run_test(
      cfg, run, [&](int64_t done) { progress.update(done, ""); }, &sumo_version);
  progress.finish();
  finish_capture(observer.get(), a.capture);
  return table;
}

// Runs as worker i of N: its share of the cells in its own SUMO, results to the shard file.
int run_shard(const config::Config& cfg, const TestArgs& a) {
  if (a.shard_file.empty()) throw ConfigError("--shard needs --shard-file");
  const auto [index, count] = parse_shard(a.shard);
  std::optional<std::filesystem::path> traffic_ckpt;
  if (!a.traffic_checkpoint.empty()) traffic_ckpt = a.traffic_checkpoint;
  evaluation::StandardTest test(cfg, evaluation::EgoSpec::parse(a.ego), traffic_ckpt);
  test.set_rss_shield(a.shield == "rss");
  test.set_rss_evaluation(!a.no_rss_evaluation);
  const std::filesystem::path ssm_file = a.shard_file + ".ssm.xml";
  World world =
      make_world(cfg, a.ssm ? evaluation::ssm_session(cfg, ssm_file) : sumo::SessionOptions{});
  auto capture = make_capture(a, *world.env);
  auto results = test.run(
      *world.env, evaluation::shard_cells(test.grid().size(), index, count),
      [] {
        const char dot = '.';
        if (::write(1, &dot, 1) < 0) {
        }  // progress for the parent; it may have gone away
      },
      capture_hook(capture.get(), cfg));
  finish_capture(capture.get(), a.capture);
  if (a.ssm) {
    capture.reset();
    world.close();  // SUMO writes the SSM output as it closes
    evaluation::fold_ssm_file(results, ssm_file);
  }
  write_file_atomic(a.shard_file, evaluation::serialize(results));
  return 0;
}

int run_test(const TestArgs& a, const dist::Ranks& ranks) {
  config::Config cfg = load(a.config, std::nullopt);
  for (const auto& s : a.sets) cfg = config::with_override(cfg, s, "test --set");
  if (!a.shard.empty()) return run_shard(cfg, a);
  const evaluation::EgoSpec ego = evaluation::EgoSpec::parse(a.ego);
  // reactive traffic for the baselines: the given traffic network, else the ego's own
  const std::string traffic = !a.traffic_checkpoint.empty() ? a.traffic_checkpoint
                              : ego.kind == evaluation::EgoSpec::Kind::kCheckpoint
                                  ? ego.checkpoint.string()
                                  : "";
  std::vector<evaluation::EgoSpec> baselines;
  for (const auto& b : a.baselines) {
    baselines.push_back(evaluation::EgoSpec::parse(b));
    if (baselines.back().kind == evaluation::EgoSpec::Kind::kCheckpoint) {
      throw ConfigError("--baselines '" + b +
                        "': a baseline is a fixed ego (constant, accel, brake, random) or a "
                        "reference (ideal, cell_plan, replan)");
    }
  }

  std::string sumo_version;
  const auto start = std::chrono::steady_clock::now();
  const evaluation::EvalTable table =
      run_table(cfg, a, ego, a.traffic_checkpoint, true, sumo_version, ranks);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // the same test for each baseline ego, in DIR/baselines/<name>/, against the same traffic
  std::vector<report::Standing> standing;
  for (const auto& b : baselines) {
    const evaluation::EvalTable bt = run_table(cfg, a, b, traffic, false, sumo_version, ranks);
    if (!ranks.root()) continue;  // rank 0 writes
    const auto dir = std::filesystem::path(a.out) / "baselines" / b.name;
    std::filesystem::create_directories(dir);
    report::write_test_report(dir, cfg, bt);
    standing.push_back(report::standing_of(bt));
  }
  if (!ranks.root()) return 0;
  report::write_test_report(a.out, cfg, table, standing);
  // run facts that differ between runs of the same test stay out of the results files
  const nlohmann::json run = {
      {"command", "test"},
      {"ego", ego.text()},
      {"jobs", a.jobs},
      {"shield", a.shield},
      {"ssm", a.ssm},
      {"ranks", ranks.size()},
      {"wall_s", wall},
      {"rampmerge", std::string(kVersion) + " (" + kGitSha + ")"},
      {"sumo", sumo_version.empty() ? nlohmann::json(nullptr) : nlohmann::json(sumo_version)}};
  write_file_atomic(std::filesystem::path(a.out) / "run.json", run.dump(2) + "\n");

  const report::Standing mine = report::standing_of(table);
  std::printf(
      "%zu cells, %lld episodes in %.2f s: %lld collisions, %lld stalls, %lld traffic collisions\n",
      table.grid.size(), static_cast<long long>(mine.episodes), wall,
      static_cast<long long>(mine.collisions), static_cast<long long>(mine.stalls),
      static_cast<long long>(mine.traffic_collisions));
  if (!standing.empty()) std::printf("\n%s\n", report::standing_markdown(mine, standing).c_str());
  std::printf("wrote %s\n", (std::filesystem::path(a.out) / "summary.json").c_str());
  return 0;
}

}  // namespace

void add_test(CLI::App& app, std::function<int()>& run, const dist::Ranks& ranks) {
  auto a = std::make_shared<TestArgs>();
  CLI::App* cmd = app.add_subcommand(
      "test",
      "Run the standard test (docs/model.md §8): every grid cell under each traffic policy in "
      "SUMO; "
      "writes "
      "DIR/collisions.csv, DIR/summary.json, DIR/tables.md, DIR/bounds.csv (and DIR/run.json)");
  cmd->add_option("--config", a->config, "Config file (TOML), e.g. configs/three_vehicle.toml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--ego", a->ego,
         "Merge controller: constant | accel | brake | random | checkpoint:PATH, ideal "
         "(the oracle's plans: the best possible, knowing each random episode's draws), "
         "cell_plan (one plan per cell, chosen on other draws: a causal reference) or replan "
         "(replans every test.replan_every_steps steps, 0.5 s by default, over sampled futures: a "
         "closed-loop causal reference)")
      ->required()
      ->check(
          parses_with([](const std::string& s) { (void)evaluation::EgoSpec::parse(s); }, "EGO"));
  cmd->add_option("--out", a->out, "Output folder (created if missing)")->required();
  cmd->add_option("--set", a->sets,
                  "Override one config key, table.key=value, e.g. test.replan_futures=30 "
                  "(repeatable)");
  cmd->add_option("--jobs", a->jobs, "Worker processes, one SUMO each; results do not depend on it")
      ->check(CLI::Range(1, 256));
  cmd->add_option(
      "--traffic-checkpoint", a->traffic_checkpoint,
      "Checkpoint whose traffic network drives reactive traffic (without it, and with a fixed "
      "ego, reactive traffic is skipped)");
  cmd->add_option(
      "--capture", a->capture,
      "Capture the episodes that end in a collision into this folder (see rampmerge replay)");
  cmd->add_flag("--capture-all", a->capture_all, "With --capture: capture every episode");
  cmd->add_flag("--no-fcd", a->no_fcd,
                "With --capture: skip SUMO's FCD output beside each capture");
  cmd->add_option("--baselines", a->baselines,
                  "Fixed or reference egos to test beside against the same traffic (e.g. "
                  "brake,constant or replan,ideal): their reports go "
                  "to DIR/baselines/<name>/, and a table of where the ego stands (collisions and "
                  "stalls next to "
                  "the best achievable and each baseline) to tables.md, summary.json and stdout")
      ->delimiter(',')
      ->check(parses_with(
          [](const std::string& s) {
            if (evaluation::EgoSpec::parse(s).kind == evaluation::EgoSpec::Kind::kCheckpoint)
              throw UsageError("--baselines '" + s +
                               "': a baseline is a fixed ego (constant, accel, brake, random) "
                               "or a reference (ideal, cell_plan, replan)");
          },
          "EGO"));
  cmd->add_option("--shield", a->shield,
                  "none, or rss: the ego acts through the RSS shield, which replaces an action "
                  "predicted to merge in RSS violation by the closest RSS-safe one (docs/model.md "
                  "§8, Safety); safety.csv counts its interventions")
      ->check(CLI::IsMember({"none", "rss"}));
  cmd->add_flag("--ssm", a->ssm,
                "Equip the merge vehicles with SUMO's SSM device (TTC, DRAC, PET; thresholds "
                "safety.ssm_*) as an independent check: safety.csv gains its per-cell minimum TTC, "
                "maximum DRAC and minimum PET");
  cmd->add_flag("--no-rss-evaluation", a->no_rss_evaluation,
                "internal: skip the safety figures (every safety column 0), to time their cost")
      ->group("");
  cmd->add_option("--shard", a->shard, "internal: run as worker i of N")
      ->check(parses_with([](const std::string& s) { (void)parse_shard(s); }, "I/N"))
      ->group("");
  cmd->add_option("--shard-file", a->shard_file, "internal: the worker's results file")->group("");
  cmd->callback([&run, &ranks, a] { run = [a, &ranks] { return run_test(*a, ranks); }; });
}

}  // namespace rampmerge::app
