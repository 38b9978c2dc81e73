// Soak benchmark (issue 16 item 7; docs/benchmarks.md): the quickstart recipe trained for
// 100,000 episodes through the real training loop (run folder, metrics.csv, a checkpoint every
// 5,000 episodes, one SUMO session), then 1,000,000 environment resets in the same session, each
// with a fresh training scenario. Samples this process's resident memory (VmRSS), its open file
// descriptors and its child processes every 10,000 episodes and every 100,000 resets.
//
// Growth is measured after warm-up: from the first sample (10,000 episodes in) to the largest
// sample after it. The replay buffers' storage is allocated and zero-filled when they are built,
// so their filling up (the lines show their sizes) does not move RSS. Each sample first returns
// the memory glibc keeps free to the system (malloc_trim): a checkpoint's serialised bytes (two
// replays of 200,000 transitions, about 40 MB) are freed, but glibc may keep them for reuse, and
// that is not growth. The lines show RSS before the trim too.
// Passes (exit 0) when RSS grows by at most 5 MB and descriptors and children do not grow at all.
// Ends with
//   RESULT name=soak rss_growth_mb=<v> episodes=<n> resets=<m> fd_growth=<k> child_growth=<c>
//
// Usage: bench_soak [--short] [--episodes N] [--resets M] [--every K]
//   --short: 10,000 episodes sampled every 1,000, and 100,000 resets (about a tenth of the run)
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "config/config.hpp"
#include "core/rng.hpp"
#include "env/world.hpp"
#include "machine.hpp"
#include "scenario/scenario.hpp"
#include "training/run_folder.hpp"
#include "training/trainer.hpp"
#include "training/training_loop.hpp"

using namespace rampmerge;
namespace fs = std::filesystem;

namespace {

struct Sample {
  double untrimmed_mb = 0;  // before malloc_trim
  double rss_mb = 0;
  int fds = 0;
  int children = 0;
};

double rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kb = 0;
      in >> kb;
      return kb / 1024.0;
    }
    std::getline(in, key);
  }
  return 0;
}

int count_fds() {
  int n = 0;
  for (auto it = fs::directory_iterator("/proc/self/fd"); it != fs::directory_iterator(); ++it) ++n;
  return n - 1;  // the iterator's own descriptor
}

// Processes whose parent is this one (SUMO helpers, ffmpeg, xvfb-run: none should be left).
int count_children() {
  const long me = long(::getpid());
  int n = 0;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const size_t close = line.rfind(')');
    if (close == std::string::npos) continue;
    char state = 0;
    long ppid = 0;
    if (std::sscanf(line.c_str() + close + 1, " %c %ld", &state, &ppid) == 2 && ppid == me) ++n;
  }
  return n;
}

Sample sample() {
  const double untrimmed = rss_mb();
  ::malloc_trim(0);
  return {untrimmed, rss_mb(), count_fds(), count_children()};
}

long long parse_count(std::string_view flag, const char* value) {
  char* end = nullptr;
  const long long n = value ? std::strtoll(value, &end, 10) : -1;
  if (value == nullptr || *end != '\0' || n < 1) {
    std::fprintf(stderr, "bench_soak: %.*s needs a whole number >= 1\n", int(flag.size()),
                 flag.data());
    std::exit(2);
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  long long episodes = 100000, resets = 1000000, every = 10000;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--short") {
      episodes = 10000, resets = 100000, every = 1000;
    } else if (a == "--episodes") {
      episodes = parse_count(a, next), ++i;
    } else if (a == "--resets") {
      resets = parse_count(a, next), ++i;
    } else if (a == "--every") {
      every = parse_count(a, next), ++i;
    } else {
      std::fprintf(stderr, "usage: bench_soak [--short] [--episodes N] [--resets M] [--every K]\n");
      return 2;
    }
  }
  const long long reset_every = std::max(1LL, resets / 10);

  config::Config cfg = config::load_config(RAMPMERGE_SOURCE_DIR "/configs/quickstart.toml");
  cfg.train.episodes = episodes;
  cfg.train.eval_grid_fraction = 0.0;  // no scorer process: this process alone is measured
  cfg.train.progress_interval_s = 0.0;
  const fs::path dir = fs::temp_directory_path() / ("rampmerge_soak_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::printf("soak: %lld training episodes sampled every %lld, then %lld resets; %s\n", episodes,
              every, resets, bench::machine().c_str());
  std::fflush(stdout);

  const auto t0 = std::chrono::steady_clock::now();
  env::World world = env::make_world(cfg);
  training::Trainer trainer(cfg, *world.env);
  trainer.set_episodes_total(episodes);
  auto run = training::RunFolder::create(dir, cfg, "soak");
  std::vector<Sample> samples;
  auto take = [&](const char* what, long long n) {
    samples.push_back(sample());
    const Sample& s = samples.back();
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "%s %lld: rss %.2f MB (%.2f before trim), %d fds, %d children, replays %d/%d, %.0f s\n",
        what, n, s.rss_mb, s.untrimmed_mb, s.fds, s.children, trainer.merge_agent().replay().size(),
        trainer.traffic_agent().replay().size(), t);
    std::fflush(stdout);
  };
  const training::LoopHooks hooks{.on_episode =
                                      [&](const training::EpisodeRecord& r) {
                                        if (r.episode % every == 0) take("episode", r.episode);
                                      },
                                  .on_checkpoint = {}};
  training::train_loop(trainer, run, cfg.train, hooks);

  // resets alone: a fresh training scenario each time, as training draws them
  Rng rng(derive_seed(cfg.seed, "soak"));
  for (long long i = 1; i <= resets; ++i) {
    world.env->reset(scenario::sample_training_scenario(cfg, rng), uint64_t(i));
    if (i % reset_every == 0) take("reset", i);
  }
  fs::remove_all(dir);

  // growth after warm-up: the largest sample after the first, against the first
  if (samples.size() < 2) {
    std::printf("soak: fewer than two samples, no figure (raise --episodes or lower --every)\n");
    return 1;
  }
  double rss = 0;
  int fds = 0, children = 0;
  for (size_t i = 1; i < samples.size(); ++i) {
    rss = std::max(rss, samples[i].rss_mb - samples[0].rss_mb);
    fds = std::max(fds, samples[i].fds - samples[0].fds);
    children = std::max(children, samples[i].children - samples[0].children);
  }
  std::printf(
      "RESULT name=soak rss_growth_mb=%.2f episodes=%lld resets=%lld fd_growth=%d "
      "child_growth=%d\n",
      rss, episodes, resets, fds, children);
  return rss <= 5.0 && fds <= 0 && children <= 0 ? 0 : 1;
}
