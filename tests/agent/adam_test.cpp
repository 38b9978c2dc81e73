#include "agent/adam.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace rampmerge::agent {
namespace {

TEST(Adam, FirstTwoStepsMatchHandComputation) {
  Adam<double> adam(2, AdamConfig{});
  std::vector<double> p{1.0, -2.0};

  // step 1, g = (0.5, -0.25): m = 0.1 g, v = 0.001 g^2, bias corrections 0.1 and 0.001, so the
  // step is lr * g / (|g| + eps): 1e-3 * 0.5 / 0.50000001 and 1e-3 * -0.25 / 0.25000001
  adam.step(p, std::vector<double>{0.5, -0.25});
  EXPECT_NEAR(p[0], 1.0 - 1e-3 * 0.5 / (0.5 + 1e-8), 1e-15);
  EXPECT_NEAR(p[1], -2.0 + 1e-3 * 0.25 / (0.25 + 1e-8), 1e-15);
  EXPECT_NEAR(p[0], 0.99900000002, 1e-13);  // the same, as digits
  EXPECT_EQ(adam.steps(), 1u);
  EXPECT_DOUBLE_EQ(adam.first_moment()(0), 0.05);
  EXPECT_DOUBLE_EQ(adam.second_moment()(0), 0.001 * 0.25);

  // step 2, g = (-0.25, 0): m = 0.9 * 0.05 + 0.1 * -0.25 = 0.02,
  // v = 0.999 * 0.00025 + 0.001 * 0.0625 = 0.00031225; corrections 0.19 and 0.001999
  const double p0 = p[0];
  adam.step(p, std::vector<double>{-0.25, 0.0});
  const double m_hat = 0.02 / 0.19;
  const double v_hat = 0.00031225 / 0.001999;
  EXPECT_NEAR(p[0], p0 - 1e-3 * m_hat / (std::sqrt(v_hat) + 1e-8), 1e-15);
  EXPECT_NEAR(adam.first_moment()(0), 0.02, 1e-17);
  EXPECT_NEAR(adam.second_moment()(0), 0.00031225, 1e-18);
  // a zero gradient still moves a parameter with momentum: m = 0.9 * -0.025 = -0.0225
  const double m1 = 0.9 * -0.025;
  const double v1 = 0.999 * (0.001 * 0.0625);
  EXPECT_NEAR(
      p[1],
      -2.0 + 1e-3 * 0.25 / (0.25 + 1e-8) - 1e-3 * (m1 / 0.19) / (std::sqrt(v1 / 0.001999) + 1e-8),
      1e-15);
}

// Far into training, 1 - beta^t is exactly 1; the optimizer must still follow the formula.
TEST(Adam, LongRunsFollowThePowFormula) {
  Adam<double> adam(1, AdamConfig{});
  std::vector<double> p{0.5};
  double m = 0.0, v = 0.0, q = 0.5;
  for (uint64_t t = 1; t <= 45000; ++t) {
    const double g = std::sin(0.001 * static_cast<double>(t)) + 0.1;
    adam.step(p, std::vector<double>{g});
    m = 0.9 * m + 0.1 * g;
    v = 0.999 * v + 0.001 * g * g;
    const double bc1 = 1.0 - std::pow(0.9, static_cast<double>(t));
    const double bc2 = 1.0 - std::pow(0.999, static_cast<double>(t));
    q -= (1e-3 / bc1) * m / (std::sqrt(v) / std::sqrt(bc2) + 1e-8);
  }
  EXPECT_NEAR(p[0], q, 1e-12);
}

TEST(Adam, ZeroGradientsLeaveParametersAndMomentsZero) {
  Adam<float> adam(16, AdamConfig{});
  std::vector<float> p(16, 0.0f), g(16, 0.0f);
  p[3] = 1.5f;
  for (int i = 0; i < 10; ++i) adam.step(p, g);
  EXPECT_EQ(p[3], 1.5f);
  EXPECT_EQ(p[0], 0.0f);
  EXPECT_EQ(adam.first_moment().cwiseAbs().sum(), 0.0f);
  EXPECT_EQ(adam.second_moment().cwiseAbs().sum(), 0.0f);
}

TEST(Adam, ConvergesOnAQuadratic) {
  // minimise sum (p - c)^2; Adam's steps are about lr in size
  AdamConfig cfg;
  cfg.lr = 0.05;
  Adam<double> adam(3, cfg);
  std::vector<double> p{3.0, -1.0, 0.0}, c{1.0, 2.0, -0.5}, g(3);
  for (int t = 0; t < 2000; ++t) {
    for (int i = 0; i < 3; ++i) g[i] = 2.0 * (p[i] - c[i]);
    adam.step(p, g);
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], c[i], 1e-3);
}

TEST(Adam, SetStateRestoresEquality) {
  Adam<double> a(4, AdamConfig{}), b(4, AdamConfig{});
  std::vector<double> p(4, 1.0), g{0.1, -0.2, 0.3, 0.0};
  a.step(p, g);
  EXPECT_FALSE(a == b);
  b.set_state(a.steps(), a.first_moment(), a.second_moment());
  EXPECT_TRUE(a == b);
}

}  // namespace
}  // namespace rampmerge::agent
