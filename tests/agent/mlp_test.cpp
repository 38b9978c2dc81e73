#include "agent/mlp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "agent_test_util.hpp"

namespace rampmerge::agent {
namespace {

// A plain reference forward pass: Eigen products on the logical weights, one layer at a time.
template <class S>
Eigen::MatrixXd reference_forward(const Mlp<S>& net, const Eigen::MatrixXd& x) {
  Eigen::MatrixXd h = x;  // batch x inputs
  for (int l = 0; l < net.num_layers(); ++l) {
    const Eigen::MatrixXd w = net.weight(l).template cast<double>();
    const Eigen::VectorXd b = net.bias(l).template cast<double>();
    Eigen::MatrixXd z = (h * w.transpose()).rowwise() + b.transpose();
    if (l + 1 < net.num_layers()) {
      h = z.cwiseMax(0.0);
    } else if (net.shape().output == OutputActivation::kTanh) {
      h = z.array().tanh().matrix();
    } else {
      h = z;
    }
  }
  return h;
}

Eigen::MatrixXd random_inputs(Rng& rng, int batch, int inputs) {
  Eigen::MatrixXd x(batch, inputs);
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = uniform(rng, -1.0, 1.0);
  return x;
}

template <class S>
class MlpTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(MlpTyped, Scalars);

TYPED_TEST(MlpTyped, BatchedForwardMatchesAReferenceImplementation) {
  using S = TypeParam;
  const double tol = std::is_same_v<S, float> ? 2e-5 : 1e-12;
  Rng rng(1);
  for (const MlpShape& shape : {MlpShape{6, {30, 30}, 1, OutputActivation::kTanh},
                                MlpShape{7, {30, 30}, 1, OutputActivation::kLinear},
                                MlpShape{5, {17, 3}, 2, OutputActivation::kTanh},
                                MlpShape{3, {65}, 20, OutputActivation::kLinear}}) {
    for (int batch : {1, 5, 16, 32, 37}) {
      Mlp<S> net(shape, rng);
      testing::randomize(net, rng, 0.5);
      auto ws = net.make_workspace(40);
      ws.set_batch(batch);
      const Eigen::MatrixXd x = random_inputs(rng, batch, shape.inputs);
      ws.input() = x.cast<S>();
      net.forward(ws);
      const Eigen::MatrixXd expected = reference_forward(net, x.cast<S>().template cast<double>());
      const Eigen::MatrixXd got = ws.output().template cast<double>();
      ASSERT_EQ(got.rows(), batch);
      EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), tol)
          << to_string(shape) << ", batch " << batch;
    }
  }
}

TYPED_TEST(MlpTyped, SingleSampleForwardMatchesTheBatchedOne) {
  using S = TypeParam;
  const double tol = std::is_same_v<S, float> ? 2e-6 : 1e-13;
  Rng rng(2);
  Mlp<S> net({6, {30, 30}, 1, OutputActivation::kTanh}, rng);
  testing::randomize(net, rng, 0.4);
  auto ws = net.make_workspace(32);
  const Eigen::MatrixXd x = random_inputs(rng, 32, 6);
  ws.input() = x.cast<S>();
  net.forward(ws);
  typename Mlp<S>::Vector scratch;
  for (int j = 0; j < 32; ++j) {
    std::vector<S> in(6);
    for (int i = 0; i < 6; ++i) in[i] = static_cast<S>(x(j, i));
    S out = 0;
    net.forward_one(in, std::span<S>(&out, 1), scratch);
    EXPECT_NEAR(out, ws.output()(j, 0), tol);
  }
}

// The float kernels use other tiles than the double ones (which the gradient check covers):
// their backward pass must agree with double's on the same parameters.
TEST(Mlp, FloatBackwardAgreesWithDouble) {
  Rng rng(3);
  for (const MlpShape& shape : {MlpShape{6, {30, 30}, 1, OutputActivation::kTanh},
                                MlpShape{7, {30, 30}, 1, OutputActivation::kLinear},
                                MlpShape{5, {17, 3}, 2, OutputActivation::kTanh}}) {
    for (int batch : {32, 7}) {
      Mlp<double> d(shape, rng);
      testing::randomize(d, rng, 0.5);
      Mlp<float> f(shape);
      const std::vector<double> p = testing::logical(d, d.flat());
      f.unpack(std::vector<float>(p.begin(), p.end()), f.flat());
      // the same (float-representable) inputs and output gradients
      const Eigen::MatrixXd x =
          random_inputs(rng, batch, shape.inputs).cast<float>().cast<double>();
      const Eigen::MatrixXd g =
          random_inputs(rng, batch, shape.outputs).cast<float>().cast<double>();
      auto wd = d.make_workspace(32);
      auto wf = f.make_workspace(32);
      wd.set_batch(batch);
      wf.set_batch(batch);
      wd.input() = x;
      wf.input() = x.cast<float>();
      d.forward(wd);
      f.forward(wf);
      wd.output_grad() = g;
      wf.output_grad() = g.cast<float>();
      Mlp<double>::Vector gd;
      Mlp<float>::Vector gf;
      d.backward(wd, &gd, 0, shape.inputs);
      f.backward(wf, &gf, 0, shape.inputs);
      const std::vector<double> ld = testing::logical(d, gd);
      const std::vector<float> lf = testing::logical(f, gf);
      const double scale =
          Eigen::Map<const Eigen::VectorXd>(ld.data(), static_cast<Eigen::Index>(ld.size()))
              .cwiseAbs()
              .maxCoeff();
      for (size_t k = 0; k < ld.size(); ++k) {
        ASSERT_NEAR(lf[k], ld[k], 1e-5 * scale) << to_string(shape) << " parameter " << k;
      }
      const Eigen::MatrixXd di = wf.input_grad().cast<double>();
      EXPECT_LT((di - wd.input_grad()).cwiseAbs().maxCoeff(),
                1e-5 * std::max(1.0, wd.input_grad().cwiseAbs().maxCoeff()));
    }
  }
}

TEST(Mlp, LillicrapInitUsesFanInBoundsAndASmallFinalLayer) {
  Rng rng(4);
  Mlp<double> net({7, {30, 30}, 1, OutputActivation::kLinear}, rng);
  const double bounds[] = {1.0 / std::sqrt(7.0), 1.0 / std::sqrt(30.0), 3e-3};
  for (int l = 0; l < 3; ++l) {
    const double w_max = net.weight(l).cwiseAbs().maxCoeff();
    const double b_max = net.bias(l).cwiseAbs().maxCoeff();
    EXPECT_LE(w_max, bounds[l]);
    EXPECT_LE(b_max, bounds[l]);
    // uniform over the whole range: the largest of 30 or more draws comes close to the bound
    // (below 0.75 of it with probability 0.75^30 < 2e-4)
    EXPECT_GT(w_max, 0.75 * bounds[l]) << "layer " << l;
    EXPECT_NEAR(net.weight(l).mean(), 0.0, 0.2 * bounds[l]) << "layer " << l;
  }
}

TEST(Mlp, InitIsDeterministicInTheRng) {
  const MlpShape shape{6, {30, 30}, 1, OutputActivation::kTanh};
  Rng a(9), b(9), c(10);
  EXPECT_TRUE(Mlp<float>(shape, a) == Mlp<float>(shape, b));
  Rng a2(9);
  EXPECT_FALSE(Mlp<float>(shape, a2) == Mlp<float>(shape, c));
}

TEST(Mlp, PackAndUnpackAreInverseAndPaddingStaysZero) {
  Rng rng(5);
  Mlp<float> net({6, {30, 30}, 1, OutputActivation::kTanh}, rng);
  EXPECT_EQ(net.num_parameters(), 6 * 30 + 30 + 30 * 30 + 30 + 30 + 1);
  const std::vector<float> p = testing::logical(net, net.flat());
  Mlp<float>::Vector again;
  net.unpack(p, again);
  // the flat vector holds nothing but the logical parameters and zeros
  EXPECT_EQ(again, net.flat());
  const double logical_sum =
      Eigen::Map<const Eigen::VectorXf>(p.data(), static_cast<Eigen::Index>(p.size()))
          .cwiseAbs()
          .sum();
  EXPECT_FLOAT_EQ(static_cast<float>(logical_sum), net.flat().cwiseAbs().sum());
}

TEST(Mlp, SoftUpdateFollowsItsFormula) {
  Rng rng(6);
  const MlpShape shape{5, {30, 30}, 1, OutputActivation::kLinear};
  Mlp<double> target(shape, rng), source(shape, rng);
  testing::randomize(target, rng, 1.0);
  testing::randomize(source, rng, 1.0);
  const Mlp<double> before = target;
  const double tau = 1e-3;
  soft_update(target, source, tau);
  for (int l = 0; l < target.num_layers(); ++l) {
    for (Eigen::Index i = 0; i < target.weight(l).size(); ++i) {
      const Eigen::Index r = i % target.weight(l).rows(), c = i / target.weight(l).rows();
      EXPECT_DOUBLE_EQ(target.weight(l)(r, c),
                       tau * source.weight(l)(r, c) + (1 - tau) * before.weight(l)(r, c));
    }
    for (Eigen::Index o = 0; o < target.bias(l).size(); ++o) {
      EXPECT_DOUBLE_EQ(target.bias(l)(o), tau * source.bias(l)(o) + (1 - tau) * before.bias(l)(o));
    }
  }
  // tau = 1 copies
  soft_update(target, source, 1.0);
  EXPECT_TRUE(target == source);
}

TEST(Mlp, ShapeToString) {
  EXPECT_EQ(to_string(MlpShape{7, {30, 30}, 1, OutputActivation::kLinear}),
            "7 -> 30 -> 30 -> 1 (linear)");
}

}  // namespace
}  // namespace rampmerge::agent
