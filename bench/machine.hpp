#pragma once
// Shared by the benchmarks: what machine this is, and a median.

#include <algorithm>
#include <string>
#include <vector>

namespace rampmerge::bench {

// "AMD EPYC, 2 cores, g++ 12.2.0" from /proc/cpuinfo and the compiler.
std::string machine();

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

}  // namespace rampmerge::bench
