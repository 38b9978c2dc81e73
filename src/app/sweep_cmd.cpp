// rampmerge sweep: independent training jobs over seeds x config variants, each trained,
// selected (its finalists on the full standard test) and tabulated with a mean and a 95 % CI.
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "app/common.hpp"
#include "config/config.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "dist/ranks.hpp"
#include "evaluation/selection.hpp"
#include "evaluation/workers.hpp"
#include "report/sweep_report.hpp"

namespace rampmerge::app {

namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string config;
  std::string seeds = "1-3";
  std::vector<std::string> sets;
  std::optional<int64_t> episodes;
  std::optional<double> minutes;
  std::string out;
  int jobs = 1;
};

// "1-5" or "1,3,7" (or a mix: "1-3,9").
std::vector<uint64_t> parse_seeds(const std::string& text) {
  std::vector<uint64_t> seeds;
  size_t at = 0;
  while (at <= text.size()) {
    const size_t comma = std::min(text.find(',', at), text.size());
    const std::string part = text.substr(at, comma - at);
    unsigned long long a = 0, b = 0;
    char extra = 0;
    if (std::sscanf(part.c_str(), "%llu-%llu%c", &a, &b, &extra) == 2 && a <= b && b - a < 10000) {
      for (auto s = a; s <= b; ++s) seeds.push_back(s);
    } else if (std::sscanf(part.c_str(), "%llu%c", &a, &extra) == 1) {
      seeds.push_back(a);
    } else {
      throw ConfigError("sweep --seeds '" + text + "': expected e.g. 1-5 or 1,3,7");
    }
    at = comma + 1;
  }
  return seeds;
}

// "table.key=v1,v2,..." into its assignments; commas inside [] or "" belong to the value.
std::vector<std::string> split_set(const std::string& set) {
  const size_t eq = set.find('=');
  if (eq == std::string::npos) throw ConfigError("sweep --set '" + set + "': expected key=v1,v2");
  const std::string key = set.substr(0, eq + 1), values = set.substr(eq + 1);
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  bool quoted = false;
  for (char c : values) {
    if (c == '"') quoted = !quoted;
    if (!quoted && c == '[') ++depth;
    if (!quoted && c == ']') --depth;
    if (c == ',' && depth == 0 && !quoted) {
      out.push_back(key + cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(key + cur);
  return out;
}

struct Variant {
  std::string name;    // "default" or its assignments joined by " "
  std::string folder;  // v<i> plus a readable tail
  config::Config config;
};

std::vector<Variant> variants_of(const config::Config& base, const std::vector<std::string>& sets) {
  std::vector<std::vector<std::string>> axes;
  for (const auto& s : sets) axes.push_back(split_set(s));
  std::vector<std::vector<std::string>> combos{{}};
  for (const auto& axis : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& c : combos) {
      for (const auto& v : axis) {
        next.push_back(c);
        next.back().push_back(v);
      }
    }
    combos = std::move(next);
  }
  std::vector<Variant> out;
  for (size_t i = 0; i < combos.size(); ++i) {
    Variant v{"default", "v" + std::to_string(i), base};
    std::string name;
    for (const auto& a : combos[i]) {
      v.config = config::with_override(v.config, a, "sweep --set");
      name += (name.empty() ? "" : " ") + a;
    }
    if (!name.empty()) v.name = name;
    std::string tail;
    for (char c : name) tail += std::isalnum(static_cast<unsigned char>(c)) || c == '.' ? c : '_';
    if (!tail.empty()) v.folder += "_" + tail.substr(0, 80);
    out.push_back(std::move(v));
  }
  return out;
}

int run_sweep(const SweepArgs& a, const dist::Ranks& ranks) {
  const config::Config base = config::load_config(a.config);
  if (base.train.eval_grid_fraction <= 0.0) {
    throw ConfigError(a.config +
                      ": train.eval_grid_fraction = 0: a sweep job needs its checkpoints scored");
  }
  const auto seeds = parse_seeds(a.seeds);
  const auto variants = variants_of(base, a.sets);
  const fs::path out = a.out;
  struct Job {
    size_t variant;
    uint64_t seed;
    fs::path dir;
  };
  std::vector<Job> jobs;
  for (size_t v = 0; v < variants.size(); ++v)
    for (uint64_t s : seeds)
      jobs.push_back({v, s, out / variants[v].folder / ("s" + std::to_string(s))});

  // every variant's config, written once; a folder that holds another sweep is refused
  if (ranks.root()) {
    for (const auto& v : variants) {
      const fs::path file = out / v.folder / "config.toml";
      fs::create_directories(file.parent_path());
      config::Config c = v.config;
      if (a.episodes) c.train.episodes = *a.episodes;
      const std::string text = config::to_toml(c);
      if (fs::exists(file) && read_file(file) != text) {
        throw ConfigError("'" + file.string() + "' holds another sweep's config (" + v.name +
                          "); use another --out");
      }
      write_file_atomic(file, text);
    }
  }
  ranks.barrier();

  // this rank's share: jobs i with i % ranks == rank, --jobs at a time; finished ones are kept
  std::vector<std::vector<std::string>> argv;
  std::vector<fs::path> logs;
  std::vector<size_t> which;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (int(i % size_t(ranks.size())) != ranks.rank()) continue;
    const Job& j = jobs[i];
    if (fs::exists(j.dir / "sweep_done")) continue;
    const fs::path cfg = out / variants[j.variant].folder / "config.toml";
    if (fs::exists(j.dir / "config.toml")) {
      argv.push_back({"train", "--out", j.dir.string(), "--resume"});
    } else {
      argv.push_back({"train", "--config", cfg.string(), "--seed", std::to_string(j.seed), "--out",
                      j.dir.string()});
      if (a.minutes)
        argv.back().insert(argv.back().end(), {"--minutes", fmt::format("{}", *a.minutes)});
    }
    logs.push_back(j.dir.string() + ".log");
    which.push_back(i);
  }
  spdlog::info("sweep: {} variant{} x {} seed{} = {} jobs into '{}'; {} to run here ({} at a time)",
               variants.size(), variants.size() == 1 ? "" : "s", seeds.size(),
               seeds.size() == 1 ? "" : "s", jobs.size(), out.string(), which.size(), a.jobs);
  std::vector<std::chrono::steady_clock::time_point> started(which.size(),
                                                             std::chrono::steady_clock::now());
  int done = 0;
  const int failed = evaluation::run_jobs(
      argv, logs, a.jobs, [&](size_t k) { started[k] = std::chrono::steady_clock::now(); },
      [&](size_t k, bool ok) {
        const Job& j = jobs[which[k]];
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started[k]).count();
        ++done;
        if (ok) write_file_atomic(j.dir / "sweep_done", fmt::format("{:.1f}\n", wall));
        spdlog::info("sweep: {} seed {} {} ({} of {} here; log '{}')", variants[j.variant].name,
                     j.seed, ok ? "done" : "FAILED", done, which.size(), logs[k].string());
      });
  const int64_t failed_all = ranks.sum(failed);
  if (failed_all > 0) {
    throw Error("sweep: " + std::to_string(failed_all) +
                " job(s) failed (see their logs beside the run folders); run the same command "
                "again to resume them");
  }
  if (!ranks.root()) return 0;

  // the table, from every job's best.csv
  std::vector<report::SweepRow> rows;
  for (const Job& j : jobs) {
    const auto best =
        evaluation::parse_selection(read_file(j.dir / "best.csv"), (j.dir / "best.csv").string());
    if (best.size() != 1) throw IoError((j.dir / "best.csv").string() + ": expected one row");
    const auto& b = best[0];
    const config::Config c = config::load_config(j.dir / "config.toml");
    double wall = 0.0;
    std::sscanf(read_file(j.dir / "sweep_done").c_str(), "%lf", &wall);
    rows.push_back({variants[j.variant].name, j.seed, c.train.episodes, b.checkpoint, b.episode,
                    b.episodes, b.collisions, b.stalls, b.excess, wall});
  }
  write_file_atomic(out / "sweep.csv", report::sweep_csv(rows));
  const std::string md = report::sweep_markdown(rows);
  write_file_atomic(out / "sweep.md", md);
  std::printf("%s\nwrote %s and %s\n", md.c_str(), (out / "sweep.csv").c_str(),
              (out / "sweep.md").c_str());
  return 0;
}

}  // namespace

void add_sweep(CLI::App& app, std::function<int()>& run, const dist::Ranks& ranks) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Train seeds x config variants, each selected on the full standard test; a table with "
      "means and 95 % CIs (under mpirun: the jobs split over ranks)");
  cmd->add_option("--config", a->config, "Base config file (TOML)")->required();
  cmd->add_option("--seeds", a->seeds, "Seeds: a range and/or a list, e.g. 1-5 or 1,3,7")
      ->capture_default_str()
      ->check(parses_with([](const std::string& s) { (void)parse_seeds(s); }, "SEEDS"));
  cmd->add_option("--set", a->sets,
                  "A variant axis: table.key=v1,v2,... (repeatable; the variants are every "
                  "combination)")
      ->check(parses_with([](const std::string& s) { (void)split_set(s); }, "KEY=V1,V2"));
  cmd->add_option("--episodes", a->episodes, "Training episodes per job (overrides train.episodes)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--minutes", a->minutes,
                  "Training wall time per job (train --minutes): each job ends after the episode "
                  "in progress once spent, and sweep.csv gives the episodes it reached; with "
                  "--episodes too, whichever comes first")
      ->check(CLI::Range(1e-6, 1e7));
  cmd->add_option("--out", a->out, "Sweep folder (created; run again to resume)")->required();
  cmd->add_option("--jobs", a->jobs,
                  "Jobs at a time (per rank under mpirun); each job's training also scores its "
                  "checkpoints in a second process")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  cmd->callback([&run, &ranks, a] { run = [a, &ranks] { return run_sweep(*a, ranks); }; });
}

}  // namespace rampmerge::app
