#pragma once

// A plain Eigen DDPG update, written the obvious way (dynamic matrices, noalias() GEMMs, Eigen's
// own products for everything), as the benchmark's in-run reference for what rampmerge_agent's
// tuned kernels gain. The layout is a template parameter so that the benchmark can compare:
//   feature-major: activations are features x batch, Y = W X;
//   batch-major:   activations are batch x features, Y = X W^T (rampmerge_agent's layout).
// Same mathematics as BasicDdpgAgent::update(): critic step, actor step through the updated
// critic, soft target updates; Adam in PyTorch's order.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "agent/ddpg_agent.hpp"

namespace rampmerge::bench {

template <class S, bool kFeatureMajor>
class PlainEigenDdpg {
 public:
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;

  // Starts from the agent's current networks and optimizer state (a fresh agent: Adam at step 0).
  PlainEigenDdpg(const agent::BasicDdpgAgent<float>& from, int batch)
      : cfg_(from.config()),
        state_dim_(from.state_dim()),
        batch_(batch),
        actor_(copy(from.actor())),
        critic_(copy(from.critic())),
        actor_t_(copy(from.actor_target())),
        critic_t_(copy(from.critic_target())) {
    for (Net* n : {&actor_, &critic_}) {
      n->m = Vector::Zero(n->params.size());
      n->v = Vector::Zero(n->params.size());
      n->grad = Vector::Zero(n->params.size());
    }
    const int d = state_dim_;
    s_ = shaped(d, batch);
    sn_ = shaped(d, batch);
    xc_ = shaped(d + 1, batch);
    xn_ = shaped(d + 1, batch);
    xp_ = shaped(d + 1, batch);
    r_ = Vector::Zero(batch);
    gd_ = Vector::Zero(batch);
    a_mid_ = 0.5 * (cfg_.a_max + cfg_.a_min);
    a_half_ = 0.5 * (cfg_.a_max - cfg_.a_min);
  }

  void update(const agent::Batch& b) {
    const int d = state_dim_;
    // inputs
    for (int j = 0; j < batch_; ++j) {
      for (int c = 0; c < d; ++c) {
        at(s_, c, j) = b.states[static_cast<size_t>(j * d + c)];
        at(sn_, c, j) = b.next_states[static_cast<size_t>(j * d + c)];
        at(xc_, c, j) = at(s_, c, j);
        at(xn_, c, j) = at(sn_, c, j);
        at(xp_, c, j) = at(s_, c, j);
      }
      at(xc_, d, j) =
          static_cast<S>(in_from_u((b.actions[static_cast<size_t>(j)] - a_mid_) / a_half_));
      r_(j) = static_cast<S>(b.rewards[static_cast<size_t>(j)] * cfg_.reward_scale);
      gd_(j) = static_cast<S>(b.dones[static_cast<size_t>(j)] ? 0.0 : cfg_.gamma);
    }
    // critic target from the target networks
    forward(actor_t_, sn_);
    for (int j = 0; j < batch_; ++j) at(xn_, d, j) = static_cast<S>(in_from_u(out(actor_t_, j)));
    forward(critic_t_, xn_);
    forward(critic_, xc_);
    Matrix g = shaped(1, batch_);
    for (int j = 0; j < batch_; ++j) {
      const S y = r_(j) + gd_(j) * out(critic_t_, j);
      at(g, 0, j) = static_cast<S>(2.0 / batch_) * (out(critic_, j) - y);
    }
    backward(critic_, xc_, g, true);
    adam(critic_, cfg_.critic_lr);
    // actor through the updated critic
    forward(actor_, s_);
    for (int j = 0; j < batch_; ++j) at(xp_, d, j) = static_cast<S>(in_from_u(out(actor_, j)));
    forward(critic_, xp_);
    g.setConstant(static_cast<S>(-1.0 / batch_));
    const Matrix dx = backward(critic_, xp_, g, false);
    Matrix gu = shaped(1, batch_);
    const S in_mul = static_cast<S>(cfg_.critic_normalized_action ? 1.0 : a_half_);
    for (int j = 0; j < batch_; ++j) at(gu, 0, j) = at(dx, d, j) * in_mul;
    backward(actor_, s_, gu, true);
    adam(actor_, cfg_.actor_lr);
    // soft target updates
    const S tau = static_cast<S>(cfg_.tau);
    critic_t_.params = tau * critic_.params + (S(1) - tau) * critic_t_.params;
    actor_t_.params = tau * actor_.params + (S(1) - tau) * actor_t_.params;
  }

  // The actor's parameters in agent::Mlp::pack() order (per layer: W column by column, then b).
  std::vector<double> actor_parameters() const { return pack(actor_); }
  std::vector<double> critic_parameters() const { return pack(critic_); }

 private:
  struct Net {
    std::vector<int> in, out;       // per layer
    std::vector<int> w_off, b_off;  // into params
    bool tanh_out = false;
    Vector params, m, v, grad;
    uint64_t t = 0;
    std::vector<Matrix> acts;  // per layer activation, in the layout
  };

  static Matrix shaped(int features, int batch) {
    return kFeatureMajor ? Matrix::Zero(features, batch) : Matrix::Zero(batch, features);
  }
  static S& at(Matrix& m, int feature, int sample) {
    return kFeatureMajor ? m(feature, sample) : m(sample, feature);
  }
  static S at(const Matrix& m, int feature, int sample) {
    return kFeatureMajor ? m(feature, sample) : m(sample, feature);
  }
  static S out(const Net& n, int sample) { return at(n.acts.back(), 0, sample); }
  double in_from_u(double u) const {
    return cfg_.critic_normalized_action ? u : a_mid_ + a_half_ * u;
  }

  static Eigen::Map<Matrix> w(Net& n, int l) {
    return {n.params.data() + n.w_off[l], n.out[l], n.in[l]};
  }
  static Eigen::Map<const Matrix> w(const Net& n, int l) {
    return {n.params.data() + n.w_off[l], n.out[l], n.in[l]};
  }
  static Eigen::Map<const Vector> b(const Net& n, int l) {
    return {n.params.data() + n.b_off[l], n.out[l]};
  }

  Net copy(const agent::Mlp<float>& m) const {
    Net n;
    int off = 0;
    for (int l = 0; l < m.num_layers(); ++l) {
      n.in.push_back(m.layer_inputs(l));
      n.out.push_back(m.layer_outputs(l));
      n.w_off.push_back(off);
      off += m.layer_inputs(l) * m.layer_outputs(l);
      n.b_off.push_back(off);
      off += m.layer_outputs(l);
      n.acts.push_back(shaped(m.layer_outputs(l), batch_));
    }
    n.tanh_out = m.shape().output == agent::OutputActivation::kTanh;
    std::vector<float> p(static_cast<size_t>(m.num_parameters()));
    m.pack(m.flat(), p);
    n.params = Eigen::Map<const Eigen::VectorXf>(p.data(), off).template cast<S>();
    return n;
  }

  static std::vector<double> pack(const Net& n) {
    std::vector<double> p(static_cast<size_t>(n.params.size()));
    for (Eigen::Index i = 0; i < n.params.size(); ++i)
      p[static_cast<size_t>(i)] = static_cast<double>(n.params(i));
    return p;
  }

  void forward(Net& n, const Matrix& x) {
    const Matrix* h = &x;
    for (size_t l = 0; l < n.acts.size(); ++l) {
      Matrix& z = n.acts[l];
      const int L = static_cast<int>(l);
      if constexpr (kFeatureMajor) {
        z.noalias() = w(n, L) * *h;
        z.colwise() += b(n, L);
      } else {
        z.noalias() = *h * w(n, L).transpose();
        z.rowwise() += b(n, L).transpose();
      }
      if (l + 1 < n.acts.size()) {
        z = z.cwiseMax(S(0));
      } else if (n.tanh_out) {
        z = z.array().tanh().matrix();
      }
      h = &z;
    }
  }

  // Backward from dL/dy; returns dL/dx; writes grad if with_grad.
  Matrix backward(Net& n, const Matrix& x, const Matrix& dy, bool with_grad) {
    Matrix d = dy;
    if (n.tanh_out) d = (d.array() * (S(1) - n.acts.back().array().square())).matrix();
    for (int l = static_cast<int>(n.acts.size()) - 1; l >= 0; --l) {
      const Matrix& h = l == 0 ? x : n.acts[static_cast<size_t>(l - 1)];
      if (with_grad) {
        Eigen::Map<Matrix> gw(n.grad.data() + n.w_off[static_cast<size_t>(l)],
                              n.out[static_cast<size_t>(l)], n.in[static_cast<size_t>(l)]);
        Eigen::Map<Vector> gb(n.grad.data() + n.b_off[static_cast<size_t>(l)],
                              n.out[static_cast<size_t>(l)]);
        if constexpr (kFeatureMajor) {
          gw.noalias() = d * h.transpose();
          gb = d.rowwise().sum();
        } else {
          gw.noalias() = d.transpose() * h;
          gb = d.colwise().sum().transpose();
        }
      }
      Matrix dx;
      if constexpr (kFeatureMajor) {
        dx.noalias() = w(n, l).transpose() * d;
      } else {
        dx.noalias() = d * w(n, l);
      }
      if (l == 0) return dx;
      d = (h.array() > S(0)).select(dx, S(0));
    }
    return d;
  }

  void adam(Net& n, double lr) {
    ++n.t;
    const double bc1 = 1.0 - std::pow(cfg_.adam.beta1, static_cast<double>(n.t));
    const double bc2 = 1.0 - std::pow(cfg_.adam.beta2, static_cast<double>(n.t));
    const S b1 = static_cast<S>(cfg_.adam.beta1), b2 = static_cast<S>(cfg_.adam.beta2);
    n.m = b1 * n.m + (S(1) - b1) * n.grad;
    n.v = b2 * n.v + (S(1) - b2) * n.grad.cwiseProduct(n.grad);
    const S step = static_cast<S>(lr / bc1);
    const S inv_sqrt_bc2 = static_cast<S>(1.0 / std::sqrt(bc2));
    const S eps = static_cast<S>(cfg_.adam.eps);
    // std::sqrt, not Eigen's .sqrt(): with AVX-512 and EIGEN_FAST_MATH that one is an approximation
    // that also flushes values below FLT_MIN to zero, which changes small Adam steps
    const Vector root = n.v.unaryExpr([](S x) { return std::sqrt(x); });
    n.params.array() -= step * n.m.array() / (root.array() * inv_sqrt_bc2 + eps);
  }

  agent::DdpgConfig cfg_;
  int state_dim_;
  int batch_;
  double a_mid_ = 0.0, a_half_ = 1.0;
  Net actor_, critic_, actor_t_, critic_t_;
  Matrix s_, sn_, xc_, xn_, xp_;
  Vector r_, gd_;
};

}  // namespace rampmerge::bench
