#include "agent/adam.hpp"

#include <cmath>
#include <cstring>

#include "core/assert.hpp"

namespace rampmerge::agent {

namespace {

// The first step from which 1 - beta^t rounds to exactly 1 (beta^t <= 2^-54), with margin.
uint64_t exact_one_from(double beta) {
  if (beta <= 0.0) return 1;
  return static_cast<uint64_t>(std::ceil(-54.0 * std::log(2.0) / std::log(beta))) + 2;
}

// 1 - beta^t; pow (slow once it underflows, as 0.9^t does after a few thousand steps) only
// while the result can differ from 1.
double bias_correction(double beta, uint64_t t, uint64_t one_from) {
  return t >= one_from ? 1.0 : 1.0 - std::pow(beta, static_cast<double>(t));
}

}  // namespace

template <class S>
Adam<S>::Adam(int n, const AdamConfig& config)
    : config_(config),
      one_from1_(exact_one_from(config.beta1)),
      one_from2_(exact_one_from(config.beta2)),
      m_(Vector::Zero(n)),
      v_(Vector::Zero(n)) {
  RM_ASSERT(n >= 0, "Adam: negative size");
}

template <class S>
void Adam<S>::step(std::span<S> params, std::span<const S> grad) {
  RM_ASSERT(static_cast<Eigen::Index>(params.size()) == m_.size() &&
                static_cast<Eigen::Index>(grad.size()) == m_.size(),
            "Adam: parameter and gradient sizes must match the optimizer");
  ++t_;
  // bias corrections in double, as PyTorch computes them on the host (Kingma and Ba 2015, Alg. 1)
  const double bc1 = bias_correction(config_.beta1, t_, one_from1_);
  const double bc2 = bias_correction(config_.beta2, t_, one_from2_);
  const S b1 = static_cast<S>(config_.beta1);
  const S b2 = static_cast<S>(config_.beta2);
  const S one_minus_b1 = static_cast<S>(1.0 - config_.beta1);
  const S one_minus_b2 = static_cast<S>(1.0 - config_.beta2);
  const S neg_step = static_cast<S>(-(config_.lr / bc1));
  const S inv_sqrt_bc2 = static_cast<S>(1.0 / std::sqrt(bc2));
  const S eps = static_cast<S>(config_.eps);

  // one fused pass; IEEE sqrt and division (the module builds with -fno-math-errno so this
  // vectorises). PyTorch divides by sqrt(1 - b2^t) where this multiplies by its inverse: a
  // rounding difference, and one division per parameter less.
  S* p = params.data();
  const S* g = grad.data();
  S* m = m_.data();
  S* v = v_.data();
  const Eigen::Index n = m_.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    const S gi = g[i];
    const S mi = m[i] * b1 + gi * one_minus_b1;
    const S vi = v[i] * b2 + one_minus_b2 * (gi * gi);
    m[i] = mi;
    v[i] = vi;
    const S denom = std::sqrt(vi) * inv_sqrt_bc2 + eps;
    p[i] = p[i] + neg_step * (mi / denom);
  }
}

template <class S>
void Adam<S>::set_state(uint64_t steps, const Vector& m, const Vector& v) {
  RM_ASSERT(m.size() == m_.size() && v.size() == v_.size(), "Adam: state of the wrong size");
  t_ = steps;
  m_ = m;
  v_ = v;
}

template <class S>
bool Adam<S>::operator==(const Adam& other) const {
  const auto bytes = sizeof(S) * static_cast<size_t>(m_.size());
  return config_ == other.config_ && t_ == other.t_ && m_.size() == other.m_.size() &&
         std::memcmp(m_.data(), other.m_.data(), bytes) == 0 &&
         std::memcmp(v_.data(), other.v_.data(), bytes) == 0;
}

template class Adam<float>;
template class Adam<double>;

}  // namespace rampmerge::agent
