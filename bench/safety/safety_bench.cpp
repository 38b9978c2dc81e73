// What the safety figures cost (docs/model.md §8, Safety): `rampmerge test --ego constant` on the
// three-vehicle grid (constant and random traffic; reactive needs a checkpoint) three ways, in
// interleaved repeats at --jobs 1 (one process: no worker scheduling in the times):
//   off   the hidden --no-rss-evaluation (no RSS, TTC or post-merge figures)
//   on    the default test (RSS evaluation on every step from the merge on)
//   ssm   the default test with --ssm (SUMO's SSM device on the merge vehicles, its XML parsed)
// Medians count. Target: on / off <= 1.20; the cost of --ssm is reported.
//
// Usage: bench_safety [--repeats N] [--config FILE]   (run from anywhere)
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "machine.hpp"

namespace {

namespace fs = std::filesystem;
using rampmerge::bench::load_average;
using rampmerge::bench::slurp;

// Runs one standard test with `extra` arguments and returns its wall time (s); exits on failure.
double run_test(const std::string& config, const std::string& extra, const fs::path& out) {
  return rampmerge::bench::time_rampmerge_test(
      RAMPMERGE_BIN, RAMPMERGE_SOURCE_DIR,
      "--config '" + config + "' --ego constant --jobs 1 " + extra, out, "bench_safety");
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
      std::fprintf(stderr, "usage: bench_safety [--repeats N] [--config FILE]\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  const fs::path tmp =
      fs::temp_directory_path() / ("rampmerge_bench_safety_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  std::printf(
      "safety_overhead: `rampmerge test --ego constant --jobs 1` on %s (constant + random "
      "traffic), RSS evaluation off / on / on with --ssm, %d interleaved repeats\n",
      config.c_str(), repeats);
  std::printf("machine: %s\n", rampmerge::bench::machine().c_str());
  run_test(config, "", tmp / "warmup");  // page cache, SUMO's network parse
  std::vector<double> off, on, ssm;
  for (int r = 0; r < repeats; ++r) {
    off.push_back(run_test(config, "--no-rss-evaluation", tmp / "off"));
    on.push_back(run_test(config, "", tmp / "on"));
    ssm.push_back(run_test(config, "--ssm", tmp / "ssm"));
    std::printf("  repeat %d: off %.2f s, on %.2f s, --ssm %.2f s; load average %s\n", r,
                off.back(), on.back(), ssm.back(), load_average().c_str());
    std::fflush(stdout);
  }
  // the safety figures change no collision count, and --ssm adds to what RSS measured
  if (slurp(tmp / "off" / "collisions.csv") != slurp(tmp / "on" / "collisions.csv") ||
      slurp(tmp / "on" / "collisions.csv") != slurp(tmp / "ssm" / "collisions.csv")) {
    std::fprintf(stderr, "bench_safety: collisions.csv differs between the three runs\n");
    return 1;
  }
  const double t_off = rampmerge::bench::median(off), t_on = rampmerge::bench::median(on),
               t_ssm = rampmerge::bench::median(ssm);
  std::printf("median: off %.2f s, on %.2f s (%.3fx; target <= 1.20), --ssm %.2f s (%.3fx)\n",
              t_off, t_on, t_on / t_off, t_ssm, t_ssm / t_off);
  fs::remove_all(tmp);
  std::printf(
      "RESULT name=safety_overhead ratio=%.3f ssm_ratio=%.3f off_s=%.2f on_s=%.2f "
      "ssm_s=%.2f\n",
      t_on / t_off, t_ssm / t_off, t_off, t_on, t_ssm);
  return 0;
}
