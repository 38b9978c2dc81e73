#include "core/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace rampmerge {
namespace {

TEST(Rng, DerivedSeedsDifferByNameAndIndex) {
  std::set<uint64_t> seeds = {derive_seed(1, "replay"), derive_seed(1, "noise"),
                              derive_seed(2, "replay"), derive_seed(1, "episode", 0),
                              derive_seed(1, "episode", 1)};
  EXPECT_EQ(seeds.size(), 5u);
  EXPECT_EQ(derive_seed(7, "sumo"), derive_seed(7, "sumo"));
}

TEST(Rng, UniformStaysInRangeWithTheRightMean) {
  Rng rng(42);
  double sum = 0.0;
  constexpr int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = uniform(rng, -5.0, 4.0);
    ASSERT_GE(u, -5.0);
    ASSERT_LT(u, 4.0);
    sum += u;
  }
  EXPECT_NEAR(sum / n, -0.5, 0.03);
}

TEST(Rng, UniformIndexCoversEveryValueEvenly) {
  Rng rng(3);
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 30000; ++i) ++counts[uniform_index(rng, 3)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

TEST(Rng, StandardNormalHasUnitMoments) {
  Rng rng(9);
  double s = 0.0, s2 = 0.0;
  constexpr int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = standard_normal(rng);
    ASSERT_TRUE(std::isfinite(z));
    s += z;
    s2 += z * z;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
}

}  // namespace
}  // namespace rampmerge
