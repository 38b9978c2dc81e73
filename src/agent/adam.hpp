#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>

namespace rampmerge::agent {

// Adam hyperparameters (Kingma and Ba 2015); the defaults are the paper's and PyTorch's.
struct AdamConfig {
  double lr = 1e-3;      // step size
  double beta1 = 0.9;    // decay of the first moment
  double beta2 = 0.999;  // decay of the second moment
  double eps = 1e-8;     // added to the bias-corrected root of the second moment

  bool operator==(const AdamConfig&) const = default;
};

// The Adam optimizer with bias correction, in PyTorch's order of operations:
//   m <- b1 m + (1 - b1) g;  v <- b2 v + (1 - b2) g^2;
//   p <- p - (lr / (1 - b1^t)) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).
// A zero gradient leaves a zero moment and the parameter unchanged, so SIMD padding stays zero.
template <class S>
class Adam {
 public:
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;

  // An optimizer for n parameters with zero moments and step count 0.
  Adam(int n, const AdamConfig& config);

  // One step: updates params in place from grad. Precondition: both have size().
  void step(std::span<S> params, std::span<const S> grad);

  int size() const { return static_cast<int>(m_.size()); }
  const AdamConfig& config() const { return config_; }
  // The number of steps taken so far.
  uint64_t steps() const { return t_; }
  // The moments, in the parameters' layout.
  const Vector& first_moment() const { return m_; }
  const Vector& second_moment() const { return v_; }

  // Replaces the whole state (for checkpoints). Precondition: sizes match size().
  void set_state(uint64_t steps, const Vector& m, const Vector& v);

  // Bitwise equality of the state (config, step count, moments).
  bool operator==(const Adam& other) const;

 private:
  AdamConfig config_;
  uint64_t one_from1_;  // steps from which 1 - beta^t is exactly 1
  uint64_t one_from2_;
  uint64_t t_ = 0;
  Vector m_;
  Vector v_;
};

extern template class Adam<float>;
extern template class Adam<double>;

}  // namespace rampmerge::agent
