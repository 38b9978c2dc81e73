// What SUMO's own drivers cost (docs/model.md §4, "SUMO-driven traffic"): `rampmerge test --ego
// constant --jobs 1` on the three-vehicle grid (648 cells, one deterministic episode each) with
// every traffic vehicle of policy `constant` (commanded by the bridge each step), and with every
// one of policy `sumo` (SUMO's Krauss drivers, no commands), in interleaved repeats at --jobs 1
// (one process: no worker scheduling in the times). Medians count. No target beyond staying
// within 2x.
//
// Usage: bench_sumo_traffic [--repeats N] [--network taper|taper_2lane] [--model Krauss|IDM]
// (run from anywhere). On taper_2lane every `sumo` episode also starts from SUMO's saved state
// (the background traffic), which the figure then includes.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "machine.hpp"

namespace {

namespace fs = std::filesystem;
using rampmerge::bench::load_average;
using rampmerge::bench::slurp;

// A three-vehicle config on `network` whose test runs only `policy` traffic.
fs::path write_config(const fs::path& dir, const std::string& network, const std::string& policy,
                      const std::string& model) {
  const fs::path p = dir / (policy + ".toml");
  std::ofstream(p) << "seed = 1\n[scene]\nkind = \"three_vehicle\"\nnetwork = \""
                   << RAMPMERGE_SOURCE_DIR << "/sumo_networks/" << network
                   << "\"\n[test]\ntraffic_policies = [\"" << policy
                   << "\"]\n[traffic]\nsumo_car_follow_model = \"" << model << "\"\n";
  return p;
}

// Runs one standard test and returns its wall time (s); exits on failure.
double run_test(const fs::path& config, const fs::path& out) {
  return rampmerge::bench::time_rampmerge_test(
      RAMPMERGE_BIN, RAMPMERGE_SOURCE_DIR,
      "--config '" + config.string() + "' --ego constant --jobs 1", out, "bench_sumo_traffic");
}

// The policy column of a collisions.csv holds only `policy`, one row per cell.
bool only_policy(const std::string& csv, const std::string& policy, size_t cells) {
  size_t rows = 0;
  for (size_t at = csv.find('\n'); at != std::string::npos && at + 1 < csv.size();
       at = csv.find('\n', at + 1)) {
    const std::string line = csv.substr(at + 1, csv.find('\n', at + 1) - at - 1);
    size_t c = 0;
    for (int commas = 0; commas < 3; ++commas) c = line.find(',', c) + 1;
    if (line.compare(c, policy.size() + 1, policy + ",") != 0) return false;
    ++rows;
  }
  return rows == cells;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5;
  std::string network = "taper", model = "Krauss";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--network" && i + 1 < argc) {
      network = argv[++i];
    } else if (a == "--model" && i + 1 < argc) {
      model = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: bench_sumo_traffic [--repeats N] [--network taper|taper_2lane] "
                   "[--model Krauss|IDM]\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  const fs::path tmp =
      fs::temp_directory_path() / ("rampmerge_bench_sumo_traffic_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const fs::path constant = write_config(tmp, network, "constant", model);
  const fs::path sumo = write_config(tmp, network, "sumo", model);
  std::printf(
      "sumo_traffic: `rampmerge test --ego constant --jobs 1`, three_vehicle on %s (648 cells, "
      "1 episode each), traffic `constant` against `sumo` (%s), %d interleaved repeats\n",
      network.c_str(), model.c_str(), repeats);
  std::printf("machine: %s\n", rampmerge::bench::machine().c_str());
  run_test(sumo, tmp / "warmup");  // page cache, SUMO's network parse
  std::vector<double> c_s, s_s;
  for (int r = 0; r < repeats; ++r) {
    c_s.push_back(run_test(constant, tmp / "constant"));
    s_s.push_back(run_test(sumo, tmp / "sumo"));
    std::printf("  repeat %d: constant %.2f s, sumo %.2f s; load average %s\n", r, c_s.back(),
                s_s.back(), load_average().c_str());
    std::fflush(stdout);
  }
  // each run did what it says: every row of its policy, one per cell
  if (!only_policy(slurp(tmp / "constant" / "collisions.csv"), "constant", 648) ||
      !only_policy(slurp(tmp / "sumo" / "collisions.csv"), "sumo", 648)) {
    std::fprintf(stderr,
                 "bench_sumo_traffic: a run's collisions.csv is not one row per cell of "
                 "its policy\n");
    return 1;
  }
  const double tc = rampmerge::bench::median(c_s), ts = rampmerge::bench::median(s_s);
  std::printf("median: constant %.2f s, sumo %.2f s (%.3fx; within 2x: %s)\n", tc, ts, ts / tc,
              ts / tc <= 2.0 ? "yes" : "no");
  fs::remove_all(tmp);
  std::printf("RESULT name=sumo_traffic ratio=%.3f sumo_s=%.2f constant_s=%.2f\n", ts / tc, ts, tc);
  return 0;
}
