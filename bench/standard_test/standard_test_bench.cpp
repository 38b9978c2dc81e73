// Wall time of the whole standard test: `rampmerge test --ego constant` on the three-vehicle
// grid (6 gaps x 12 ramp lengths x 9 differentials) under every traffic policy that can run
// without a trained network (constant and random: reactive traffic needs a checkpoint, so the
// test skips it), at --jobs 1 and --jobs 2. Repeats alternate between the two; medians count.
//
// Usage: bench_standard_test [--repeats N] [--config FILE]   (run from anywhere)
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "machine.hpp"

namespace {

namespace fs = std::filesystem;
using rampmerge::bench::load_average;
using rampmerge::bench::slurp;

// CPU time (user + system, s) of every finished child process so far.
double children_cpu_s() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Runs one standard test and returns its wall time (s), or exits if it fails; adds its CPU time
// (all its processes) to *cpu_s.
double run_test(const std::string& config, int jobs, const fs::path& out, double* cpu_s = nullptr) {
  const double c0 = children_cpu_s();
  const double s = rampmerge::bench::time_rampmerge_test(
      RAMPMERGE_BIN, RAMPMERGE_SOURCE_DIR,
      "--config '" + config + "' --ego constant --jobs " + std::to_string(jobs), out,
      "bench_standard_test");
  if (cpu_s) *cpu_s = children_cpu_s() - c0;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  std::string config = "configs/three_vehicle.toml";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--config" && i + 1 < argc) {
      config = argv[++i];
    } else {
      std::fprintf(stderr, "usage: bench_standard_test [--repeats N] [--config FILE]\n");
      return 2;
    }
  }
  const fs::path tmp =
      fs::temp_directory_path() / ("rampmerge_bench_standard_test_" + std::to_string(::getpid()));
  fs::create_directories(tmp);

  std::printf(
      "standard_test: `rampmerge test --ego constant` on %s, policies constant + random "
      "(reactive skipped: no traffic checkpoint), %d interleaved repeats per job count\n",
      config.c_str(), repeats);
  std::printf("machine: %s\n", rampmerge::bench::machine().c_str());
  run_test(config, 2, tmp / "warmup");  // page cache, SUMO's network parse
  std::vector<double> one, two, cpu1, cpu2;
  for (int r = 0; r < repeats; ++r) {
    double c1 = 0, c2 = 0;
    one.push_back(run_test(config, 1, tmp / "jobs1", &c1));
    two.push_back(run_test(config, 2, tmp / "jobs2", &c2));
    cpu1.push_back(c1);
    cpu2.push_back(c2);
    // CPU time shows whether a slow repeat was the test or a busy machine
    std::printf(
        "  repeat %d: --jobs 1 %.2f s (cpu %.2f s), --jobs 2 %.2f s (cpu %.2f s); load average "
        "%s\n",
        r, one.back(), c1, two.back(), c2, load_average().c_str());
    std::fflush(stdout);
  }
  // the two must have computed the same thing
  for (const char* f : {"collisions.csv", "summary.json", "tables.md"}) {
    if (slurp(tmp / "jobs1" / f) != slurp(tmp / "jobs2" / f)) {
      std::fprintf(stderr, "bench_standard_test: %s differs between --jobs 1 and --jobs 2\n", f);
      return 1;
    }
  }
  // episodes per run: the sum of collisions.csv's episodes column
  long long episodes = 0;
  {
    std::istringstream in(slurp(tmp / "jobs1" / "collisions.csv"));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      size_t p = 0;
      for (int c = 0; c < 4; ++c) p = line.find(',', p) + 1;
      episodes += std::atoll(line.c_str() + p);
    }
  }
  const double t1 = rampmerge::bench::median(one), t2 = rampmerge::bench::median(two);
  std::printf(
      "median: --jobs 1 %.2f s, --jobs 2 %.2f s, speed-up %.2f (target: --jobs 2 <= 15 s); cpu "
      "%.2f s vs "
      "%.2f s\n",
      t1, t2, t1 / t2, rampmerge::bench::median(cpu1), rampmerge::bench::median(cpu2));
  std::printf("episodes per run: %lld\n", episodes);
  fs::remove_all(tmp);
  std::printf("RESULT name=standard_test ratio=%.3f jobs1_s=%.2f jobs2_s=%.2f\n", t1 / t2, t1, t2);
  return 0;
}
