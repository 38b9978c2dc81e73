#pragma once
// Shared by the benchmarks: what machine this is, a median, and timed `rampmerge test` runs.

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace rampmerge::bench {

// "AMD EPYC, 2 cores, g++ 12.2.0" from /proc/cpuinfo and the compiler.
std::string machine();

// A file's bytes ("" if it cannot be read).
std::string slurp(const std::filesystem::path& p);

// The 1-minute load average, from /proc/loadavg ("?" if unreadable).
std::string load_average();

// Runs `BIN test ARGS --out OUT` from `source_dir` (OUT emptied first; stdout dropped, stderr to
// OUT.err) and returns its wall time in s. BIN is $RAMPMERGE_BIN, else `default_bin`. On failure
// prints the command and its stderr, prefixed with `bench`, and exits 1.
double time_rampmerge_test(const std::string& default_bin, const std::string& source_dir,
                           const std::string& args, const std::filesystem::path& out,
                           const char* bench);

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

}  // namespace rampmerge::bench
