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
// Then replay's children: one captured episode replayed R times into a video without a display
// (`rampmerge replay FILE --video`, which runs itself under xvfb-run, and xvfb-run starts Xvfb;
// sumo-gui writes the frames and ffmpeg assembles them). Each replay starts in a session of its
// own, so whatever it leaves running (an Xvfb, an ffmpeg, a sumo-gui) is found by its session id
// once it has exited; a replay must also leave no temp frames or GUI settings file behind.
// Passes (exit 0) when RSS grows by at most 5 MB, descriptors and children do not grow at all, and
// every replay exits 0 leaving nothing behind. Ends with
//   RESULT name=soak rss_growth_mb=<v> episodes=<n> resets=<m> fd_growth=<k> child_growth=<c>
//          replays=<r> replay_leftovers=<l>
//
// Usage: bench_soak [--short] [--episodes N] [--resets M] [--every K] [--replays R]
//   --short: 10,000 episodes sampled every 1,000, 100,000 resets and 10 replays (about a tenth)
//   --replays 0 skips the replays (they need xvfb-run and ffmpeg: tools/install.sh --with-bench)
#include <fcntl.h>
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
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

// Processes whose /proc/PID/stat matches `keep(state, ppid, sid)`, with their names.
template <class Keep>
std::vector<std::string> processes(Keep keep) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const size_t open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    char state = 0;
    long ppid = 0, pgrp = 0, sid = 0;
    if (std::sscanf(line.c_str() + close + 1, " %c %ld %ld %ld", &state, &ppid, &pgrp, &sid) == 4 &&
        keep(state, ppid, sid)) {
      found.push_back(pid + " " + line.substr(open + 1, close - open - 1));
    }
  }
  return found;
}

// Processes whose parent is this one (SUMO helpers, replays: none should be left).
int count_children() {
  const long me = long(::getpid());
  // an unreaped (zombie) child counts: it is a leak too
  return int(processes([me](char, long ppid, long) { return ppid == me; }).size());
}

// The replay GUI settings files in the temp folder (rampmerge_gui_<pid>.xml).
std::set<std::string> gui_settings_files() {
  std::set<std::string> found;
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path())) {
    const std::string name = e.path().filename();
    if (name.rfind("rampmerge_gui_", 0) == 0 && e.path().extension() == ".xml") {
      found.insert(e.path().string());
    }
  }
  return found;
}

// Runs `bin replay capture --video DIR/replay.mp4` in a session of its own, without a display, and
// returns what it left behind: processes of its session still alive, files in DIR other than the
// video, its GUI settings file. Exits the bench if the replay fails.
std::vector<std::string> replay_once(const std::string& bin, const fs::path& capture,
                                     const fs::path& dir) {
  const std::set<std::string> before = gui_settings_files();
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path video = dir / "replay.mp4", log = dir.string() + ".log";
  const pid_t pid = ::fork();
  if (pid < 0) {
    std::perror("bench_soak: fork");
    std::exit(1);
  }
  if (pid == 0) {
    ::setsid();
    ::unsetenv("DISPLAY");
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2), ::close(fd);
    const std::string cap = capture.string(), out = video.string();
    ::execl(bin.c_str(), bin.c_str(), "replay", cap.c_str(), "--video", out.c_str(), "--frame-size",
            "320x180", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !fs::is_regular_file(video)) {
    std::fprintf(stderr, "bench_soak: '%s replay %s --video %s' failed (status %d); its log: %s\n",
                 bin.c_str(), capture.c_str(), video.c_str(), status, log.c_str());
    std::exit(1);
  }
  // xvfb-run stops its Xvfb before it exits, but give a process on its way out a moment
  std::vector<std::string> left;
  for (int tries = 0; tries < 20; ++tries) {
    // alive in its session; a zombie there is on its way out, its parent reaps it
    left =
        processes([pid](char state, long, long sid) { return state != 'Z' && sid == long(pid); });
    if (left.empty()) break;
    ::usleep(50000);
  }
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path() != video) left.push_back("file " + e.path().string());
  }
  // the GUI settings file (temp dir, named after the process that ran sumo-gui) must be gone
  for (const std::string& f : gui_settings_files()) {
    if (!before.count(f)) left.push_back("file " + f);
  }
  fs::remove(log);
  return left;
}

Sample sample() {
  const double untrimmed = rss_mb();
  ::malloc_trim(0);
  return {untrimmed, rss_mb(), count_fds(), count_children()};
}

long long parse_count(std::string_view flag, const char* value, long long least = 1) {
  char* end = nullptr;
  const long long n = value ? std::strtoll(value, &end, 10) : -1;
  if (value == nullptr || *end != '\0' || n < least) {
    std::fprintf(stderr, "bench_soak: %.*s needs a whole number >= %lld\n", int(flag.size()),
                 flag.data(), least);
    std::exit(2);
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  long long episodes = 100000, resets = 1000000, every = 10000, replays = 100;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
    if (a == "--short") {
      episodes = 10000, resets = 100000, every = 1000, replays = 10;
    } else if (a == "--episodes") {
      episodes = parse_count(a, next), ++i;
    } else if (a == "--resets") {
      resets = parse_count(a, next), ++i;
    } else if (a == "--every") {
      every = parse_count(a, next), ++i;
    } else if (a == "--replays") {
      replays = parse_count(a, next, 0), ++i;
    } else {
      std::fprintf(stderr,
                   "usage: bench_soak [--short] [--episodes N] [--resets M] [--every K] "
                   "[--replays R]\n");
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
  std::printf(
      "soak: %lld training episodes sampled every %lld, then %lld resets, then %lld replays; %s\n",
      episodes, every, resets, replays, bench::machine().c_str());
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

  // replay's children: one captured episode of the recipe, replayed into a video again and again
  const char* env_bin = std::getenv("RAMPMERGE_BIN");
  const std::string bin = env_bin ? env_bin : RAMPMERGE_BIN;
  long long leftovers = 0;
  if (replays > 0) {
    const fs::path captures = dir / "captures";
    const std::string cmd = "'" + bin +
                            "' simulate --config '" RAMPMERGE_SOURCE_DIR
                            "/configs/quickstart.toml' --episodes 1 --no-fcd --capture '" +
                            captures.string() + "' >/dev/null";
    fs::path capture;
    if (std::system(cmd.c_str()) == 0 && fs::is_directory(captures)) {
      for (const auto& e : fs::directory_iterator(captures)) {
        if (e.path().extension() == ".capture") capture = e.path();
      }
    }
    if (capture.empty()) {
      std::fprintf(stderr, "bench_soak: '%s' wrote no capture\n", cmd.c_str());
      return 1;
    }
    const long long replay_every = std::max(1LL, replays / 10);
    for (long long i = 1; i <= replays; ++i) {
      for (const std::string& l : replay_once(bin, capture, dir / "replay")) {
        std::printf("replay %lld left behind: %s\n", i, l.c_str());
        ++leftovers;
      }
      if (i % replay_every == 0) take("replay", i);
    }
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
      "child_growth=%d replays=%lld replay_leftovers=%lld\n",
      rss, episodes, resets, fds, children, replays, leftovers);
  return rss <= 5.0 && fds <= 0 && children <= 0 && leftovers == 0 ? 0 : 1;
}
