// Backpropagation against central finite differences, in double (label: gradcheck).

#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "agent/mlp.hpp"
#include "agent_test_util.hpp"

namespace rampmerge::agent {
namespace {

using testing::rel_error;
using Net = Mlp<double>;

constexpr double kStep = 1e-5;       // central difference step
constexpr double kTolerance = 1e-5;  // relative error

struct Case {
  MlpShape shape;
  int batch;
  double param_bound;  // 0: Lillicrap init
  const char* name;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name << " (" << to_string(c.shape) << ", batch " << c.batch << ")";
}

// L = sum_j sum_o R(j, o) y(j, o) for fixed random weights R.
double loss(const Net& net, Net::Workspace& ws, const Eigen::MatrixXd& r) {
  net.forward(ws);
  return (ws.output().array() * r.array()).sum();
}

// The ReLU pattern of every hidden layer: a finite difference across a kink is not a derivative.
std::vector<bool> relu_pattern(const Net::Workspace& ws, int hidden_layers) {
  std::vector<bool> p;
  for (int l = 0; l < hidden_layers; ++l) {
    const auto a = ws.activation(l);
    for (Eigen::Index i = 0; i < a.size(); ++i) p.push_back(a(i % a.rows(), i / a.rows()) > 0.0);
  }
  return p;
}

class MlpGradcheck : public ::testing::TestWithParam<Case> {};

TEST_P(MlpGradcheck, BackpropMatchesCentralDifferences) {
  const Case c = GetParam();
  Rng rng(derive_seed(11, "gradcheck", static_cast<uint64_t>(c.batch)));
  Net net(c.shape, rng);
  if (c.param_bound > 0.0) testing::randomize(net, rng, c.param_bound);
  const int hidden = static_cast<int>(c.shape.hidden.size());

  Net::Workspace ws = net.make_workspace(c.batch + 3);
  ws.set_batch(c.batch);
  for (Eigen::Index i = 0; i < ws.input().size(); ++i) {
    ws.input()(i % c.batch, i / c.batch) = uniform(rng, -1.0, 1.0);
  }
  Eigen::MatrixXd r(c.batch, c.shape.outputs);
  for (Eigen::Index i = 0; i < r.size(); ++i) r(i) = uniform(rng, -1.0, 1.0);

  // analytic: parameters and every input column
  const double l0 = loss(net, ws, r);
  ASSERT_TRUE(std::isfinite(l0));
  const std::vector<bool> base_pattern = relu_pattern(ws, hidden);
  ws.output_grad() = r;
  Net::Vector grad;
  net.backward(ws, &grad, 0, c.shape.inputs);
  const std::vector<double> g = testing::logical(net, grad);
  const Eigen::MatrixXd input_grad = ws.input_grad();

  // numeric: every logical parameter
  std::vector<double> p(static_cast<size_t>(net.num_parameters()));
  net.pack(net.flat(), p);
  Net probe = net;
  int checked = 0;
  int skipped = 0;
  double worst = 0.0;
  for (size_t k = 0; k < p.size(); ++k) {
    std::vector<double> q = p;
    q[k] = p[k] + kStep;
    probe.unpack(q, probe.flat());
    const double lp = loss(probe, ws, r);
    const bool same_p = relu_pattern(ws, hidden) == base_pattern;
    q[k] = p[k] - kStep;
    probe.unpack(q, probe.flat());
    const double lm = loss(probe, ws, r);
    const bool same_m = relu_pattern(ws, hidden) == base_pattern;
    if (!same_p || !same_m) {
      ++skipped;
      continue;
    }
    const double numeric = (lp - lm) / (2.0 * kStep);
    const double e = rel_error(g[k], numeric);
    worst = std::max(worst, e);
    EXPECT_LT(e, kTolerance) << "parameter " << k << ": backprop " << g[k] << ", numeric "
                             << numeric;
    ++checked;
  }
  EXPECT_LE(skipped, static_cast<int>(p.size()) / 100) << "too many parameters next to a ReLU kink";

  // numeric: every input of every sample (for the critic this includes the action column)
  const Eigen::MatrixXd x0 = ws.input();
  for (int j = 0; j < c.batch; ++j) {
    for (int i = 0; i < c.shape.inputs; ++i) {
      ws.input() = x0;
      ws.input()(j, i) = x0(j, i) + kStep;
      const double lp = loss(net, ws, r);
      const bool same_p = relu_pattern(ws, hidden) == base_pattern;
      ws.input()(j, i) = x0(j, i) - kStep;
      const double lm = loss(net, ws, r);
      const bool same_m = relu_pattern(ws, hidden) == base_pattern;
      if (!same_p || !same_m) continue;
      const double numeric = (lp - lm) / (2.0 * kStep);
      const double e = rel_error(input_grad(j, i), numeric);
      worst = std::max(worst, e);
      EXPECT_LT(e, kTolerance) << "input (" << j << ", " << i << "): backprop " << input_grad(j, i)
                               << ", numeric " << numeric;
    }
  }
  EXPECT_GT(checked, 0);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, MlpGradcheck,
    ::testing::Values(
        // the paper's actor and critic (merge state 6), Lillicrap init and larger weights
        Case{{6, {30, 30}, 1, OutputActivation::kTanh}, 32, 0.0, "MergeActorLillicrap"},
        Case{{7, {30, 30}, 1, OutputActivation::kLinear}, 32, 0.0, "MergeCriticLillicrap"},
        Case{{6, {30, 30}, 1, OutputActivation::kTanh}, 32, 0.4, "MergeActor"},
        Case{{7, {30, 30}, 1, OutputActivation::kLinear}, 32, 0.4, "MergeCritic"},
        // traffic critic (state 5), a batch that is not a multiple of the SIMD width
        Case{{6, {30, 30}, 1, OutputActivation::kLinear}, 5, 0.4, "TrafficCriticBatch5"},
        // odd widths and several outputs exercise every tile remainder and the padding
        Case{{5, {17, 3}, 2, OutputActivation::kTanh}, 37, 0.5, "OddWidths"},
        Case{{3, {33}, 4, OutputActivation::kLinear}, 9, 0.5, "OneWideLayer"},
        Case{{2, {1, 40, 9}, 1, OutputActivation::kTanh}, 16, 0.7, "WidthOneLayer"}),
    [](const ::testing::TestParamInfo<Case>& param) { return std::string(param.param.name); });

}  // namespace
}  // namespace rampmerge::agent
