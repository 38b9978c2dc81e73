#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string_view>

namespace rampmerge {

// The one random engine type. Every function that draws takes an Rng& explicitly.
using Rng = std::mt19937_64;

// Mixes a 64-bit value (splitmix64 finaliser).
constexpr uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Derives the seed of a named component ("replay", "noise", "sumo", "eval/3") from the run seed.
constexpr uint64_t derive_seed(uint64_t seed, std::string_view name) {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a over the name
  for (char c : name) {
    h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  }
  return mix64(seed ^ mix64(h));
}

// Derives the seed of the i-th item of a named stream ("episode", 42).
constexpr uint64_t derive_seed(uint64_t seed, std::string_view name, uint64_t index) {
  return mix64(derive_seed(seed, name) + mix64(index));
}

// A uniform double in [0, 1), from the top 53 bits of one draw. Portable across standard libraries.
inline double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// A uniform double in [lo, hi).
inline double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

// A uniform integer in [0, n). Precondition: n > 0.
inline uint64_t uniform_index(Rng& rng, uint64_t n) {
  // Lemire's multiply-shift; the bias (below n / 2^64) is irrelevant here.
  __extension__ using u128 = unsigned __int128;
  return static_cast<uint64_t>((static_cast<u128>(rng()) * n) >> 64);
}

// A standard normal draw (Box-Muller, one value per call, so the engine is the only state).
inline double standard_normal(Rng& rng) {
  const double u1 = 1.0 - uniform01(rng);  // (0, 1]
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace rampmerge
