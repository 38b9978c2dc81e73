#include "agent/gaussian_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rampmerge::agent {
namespace {

TEST(GaussianNoise, HasZeroMeanAndSigmaSpread) {
  GaussianNoise noise(2.25, 0.999995, 1);
  double s = 0.0, s2 = 0.0;
  constexpr int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double x = noise.sample();
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.03);
  EXPECT_NEAR(std::sqrt(s2 / n), 2.25, 0.03);
  EXPECT_EQ(noise.sigma(), 2.25);  // sampling does not decay
}

TEST(GaussianNoise, DecaysGeometrically) {
  GaussianNoise noise(2.0, 0.5, 1);
  noise.decay();
  noise.decay();
  EXPECT_EQ(noise.sigma(), 0.5);
  EXPECT_EQ(noise.decays(), 2u);
  GaussianNoise slow(2.25, 0.999995, 1);
  for (int i = 0; i < 100000; ++i) slow.decay();
  EXPECT_NEAR(slow.sigma(), 2.25 * std::pow(0.999995, 100000), 1e-9);
}

TEST(GaussianNoise, SaveLoadContinuesTheSameDraws) {
  GaussianNoise a(1.0, 0.9, 42);
  a.sample();
  a.decay();
  BinaryWriter w;
  a.save(w);
  GaussianNoise b(5.0, 0.9, 7);
  BinaryReader r(w.bytes(), "test");
  b.load(r);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(a.sample(), b.sample());
}

}  // namespace
}  // namespace rampmerge::agent
