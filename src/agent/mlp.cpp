#include "agent/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "agent/kernels.hpp"
#include "core/assert.hpp"

namespace rampmerge::agent {

std::string to_string(const MlpShape& shape) {
  std::ostringstream os;
  os << shape.inputs;
  for (int w : shape.hidden) os << " -> " << w;
  os << " -> " << shape.outputs
     << (shape.output == OutputActivation::kTanh ? " (tanh)" : " (linear)");
  return os.str();
}

namespace {

// The widths of all layers' outputs, input first: inputs, hidden..., outputs.
std::vector<int> widths(const MlpShape& shape) {
  std::vector<int> w;
  w.push_back(shape.inputs);
  w.insert(w.end(), shape.hidden.begin(), shape.hidden.end());
  w.push_back(shape.outputs);
  return w;
}

void check_shape(const MlpShape& shape) {
  RM_ASSERT(shape.inputs >= 1 && shape.outputs >= 1, "MLP needs at least one input and output");
  for (int w : shape.hidden) RM_ASSERT(w >= 1, "MLP hidden widths must be >= 1");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// MlpWorkspace

template <class S>
MlpWorkspace<S>::MlpWorkspace(const MlpShape& shape, int max_batch) {
  check_shape(shape);
  RM_ASSERT(max_batch >= 1, "workspace batch must be >= 1");
  constexpr int PS = detail::kPacketSize<S>;
  max_batch_ = max_batch;
  batch_ = max_batch;
  ld_ = detail::round_up(max_batch, PS);
  const std::vector<int> w = widths(shape);
  const int widest = *std::max_element(w.begin(), w.end());
  input_ = Matrix::Zero(ld_, shape.inputs + 1);
  input_.col(shape.inputs).setOnes();
  for (size_t l = 1; l < w.size(); ++l) {
    act_.push_back(Matrix::Zero(ld_, w[l] + 1));
    act_.back().col(w[l]).setOnes();
  }
  output_grad_ = Matrix::Zero(ld_, shape.outputs);
  input_grad_ = Matrix::Zero(ld_, shape.inputs);
  delta_[0] = Matrix::Zero(ld_, widest);
  delta_[1] = Matrix::Zero(ld_, widest);
  delta_t_ = Matrix::Zero(detail::round_up(widest + 1, PS), ld_);
}

template <class S>
void MlpWorkspace<S>::set_batch(int batch) {
  RM_ASSERT(batch >= 1 && batch <= max_batch_, "batch outside [1, max_batch]");
  batch_ = batch;
  // padding rows stay zero, so they are finite in the forward pass and zero in the backward pass
  const int rows = detail::round_up(batch, detail::kPacketSize<S>);
  if (rows > batch) {
    // (not the column of ones)
    input_.block(batch, 0, rows - batch, input_.cols() - 1).setZero();
    output_grad_.middleRows(batch, rows - batch).setZero();
  }
}

// ---------------------------------------------------------------------------------------------
// Mlp

template <class S>
Mlp<S>::Mlp(const MlpShape& shape) : shape_(shape) {
  check_shape(shape);
  constexpr int PS = detail::kPacketSize<S>;
  const std::vector<int> w = widths(shape);
  int offset = 0;
  for (size_t l = 0; l + 1 < w.size(); ++l) {
    Layer layer;
    layer.in = w[l];
    layer.out = w[l + 1];
    layer.ldw = layer.out == 1 ? 1 : detail::round_up(layer.out, PS);
    layer.w_offset = offset;
    offset += detail::round_up(layer.ldw * layer.in, PS);
    layer.b_offset = offset;
    RM_ASSERT(layer.out == 1 || layer.b_offset == layer.w_offset + layer.ldw * layer.in,
              "MLP layout: the bias must be the column after the weights");
    offset += detail::round_up(layer.out, PS);
    layers_.push_back(layer);
  }
  flat_ = Vector::Zero(offset);
}

template <class S>
Mlp<S>::Mlp(const MlpShape& shape, Rng& rng) : Mlp(shape) {
  init_lillicrap(rng);
}

template <class S>
void Mlp<S>::init_lillicrap(Rng& rng) {
  // weights and biases: fan-in uniform, final layer U[-3e-3, 3e-3] (Lillicrap et al. 2016, 7)
  for (int l = 0; l < num_layers(); ++l) {
    const bool last = l + 1 == num_layers();
    const double bound = last ? 3e-3 : 1.0 / std::sqrt(static_cast<double>(layers_[l].in));
    MatrixMap w = weight(l);
    for (Eigen::Index i = 0; i < w.cols(); ++i) {
      for (Eigen::Index o = 0; o < w.rows(); ++o)
        w(o, i) = static_cast<S>(uniform(rng, -bound, bound));
    }
    VectorMap b = bias(l);
    for (Eigen::Index o = 0; o < b.size(); ++o) b(o) = static_cast<S>(uniform(rng, -bound, bound));
  }
}

template <class S>
typename Mlp<S>::MatrixMap Mlp<S>::weight(int l) {
  const Layer& L = layers_[l];
  return MatrixMap(flat_.data() + L.w_offset, L.out, L.in, Eigen::OuterStride<>(L.ldw));
}

template <class S>
typename Mlp<S>::ConstMatrixMap Mlp<S>::weight(int l) const {
  const Layer& L = layers_[l];
  return ConstMatrixMap(flat_.data() + L.w_offset, L.out, L.in, Eigen::OuterStride<>(L.ldw));
}

template <class S>
typename Mlp<S>::VectorMap Mlp<S>::bias(int l) {
  return VectorMap(flat_.data() + layers_[l].b_offset, layers_[l].out);
}

template <class S>
typename Mlp<S>::ConstVectorMap Mlp<S>::bias(int l) const {
  return ConstVectorMap(flat_.data() + layers_[l].b_offset, layers_[l].out);
}

template <class S>
int Mlp<S>::num_parameters() const {
  int n = 0;
  for (const Layer& L : layers_) n += L.out * L.in + L.out;
  return n;
}

template <class S>
void Mlp<S>::pack(const Vector& padded, std::span<S> out) const {
  RM_ASSERT(padded.size() == flat_.size(), "pack: vector is not in this network's layout");
  RM_ASSERT(static_cast<int>(out.size()) == num_parameters(), "pack: wrong output size");
  size_t k = 0;
  for (const Layer& L : layers_) {
    for (int i = 0; i < L.in; ++i) {
      for (int o = 0; o < L.out; ++o) out[k++] = padded(L.w_offset + i * L.ldw + o);
    }
    for (int o = 0; o < L.out; ++o) out[k++] = padded(L.b_offset + o);
  }
}

template <class S>
void Mlp<S>::unpack(std::span<const S> in, Vector& padded) const {
  RM_ASSERT(static_cast<int>(in.size()) == num_parameters(), "unpack: wrong input size");
  if (padded.size() != flat_.size()) padded = Vector::Zero(flat_.size());
  size_t k = 0;
  for (const Layer& L : layers_) {
    for (int i = 0; i < L.in; ++i) {
      for (int o = 0; o < L.out; ++o) padded(L.w_offset + i * L.ldw + o) = in[k++];
    }
    for (int o = 0; o < L.out; ++o) padded(L.b_offset + o) = in[k++];
  }
}

template <class S>
void Mlp<S>::forward_one(std::span<const S> in, std::span<S> out, Vector& scratch) const {
  RM_ASSERT(static_cast<int>(in.size()) == shape_.inputs, "forward_one: wrong input size");
  RM_ASSERT(static_cast<int>(out.size()) == shape_.outputs, "forward_one: wrong output size");
  int widest = shape_.outputs;
  for (int w : shape_.hidden) widest = std::max(widest, w);
  if (scratch.size() < 2 * widest) scratch.resize(2 * widest);
  // ping-pong between the two halves of scratch, one matrix-vector product per layer
  Eigen::Map<const Vector> x0(in.data(), shape_.inputs);
  S* buf[2] = {scratch.data(), scratch.data() + widest};
  for (int l = 0; l < num_layers(); ++l) {
    const Layer& L = layers_[l];
    const bool last = l + 1 == num_layers();
    S* y_data = last ? out.data() : buf[l % 2];
    Eigen::Map<Vector> y(y_data, L.out);
    if (l == 0) {
      y.noalias() = weight(l) * x0;
    } else {
      y.noalias() = weight(l) * Eigen::Map<const Vector>(buf[(l - 1) % 2], L.in);
    }
    y += bias(l);
    if (!last) {
      y = y.cwiseMax(S(0));
    } else if (shape_.output == OutputActivation::kTanh) {
      y = y.array().tanh().matrix();
    }
  }
}

template <class S>
void Mlp<S>::forward(Workspace& ws) const {
  RM_ASSERT(ws.input_.cols() == shape_.inputs + 1 && ws.act_.size() == layers_.size(),
            "forward: workspace made for another shape");
  const int rows = detail::round_up(ws.batch_, detail::kPacketSize<S>);
  const int ld = ws.ld_;
  const S* x = ws.input_.data();
  for (int l = 0; l < num_layers(); ++l) {
    const Layer& L = layers_[l];
    const S* w = flat_.data() + L.w_offset;
    const S* b = flat_.data() + L.b_offset;
    S* y = ws.act_[l].data();
    // y = act(x W^T + b): hidden layers ReLU, the output layer linear or tanh
    if (l + 1 < num_layers()) {
      detail::gemm<S, true>(rows, L.in, L.out, x, ld, w, L.ldw,
                            detail::BiasEpilogue<S, true>{y, ld, b});
    } else {
      detail::gemm<S, true>(rows, L.in, L.out, x, ld, w, L.ldw,
                            detail::BiasEpilogue<S, false>{y, ld, b});
      if (shape_.output == OutputActivation::kTanh) {
        // (the output block only: its extra column is the unused bias column of ones)
        auto out = ws.act_[l].topLeftCorner(rows, L.out).array();
        out = out.tanh();
      }
    }
    x = y;
  }
}

template <class S>
void Mlp<S>::backward(Workspace& ws, Vector* grad, int in_begin, int in_count,
                      S output_pull) const {
  RM_ASSERT(ws.input_.cols() == shape_.inputs + 1 && ws.act_.size() == layers_.size(),
            "backward: workspace made for another shape");
  RM_ASSERT(in_begin >= 0 && in_count >= 0 && in_begin + in_count <= shape_.inputs,
            "backward: input-gradient columns out of range");
  if (grad != nullptr && grad->size() != flat_.size()) *grad = Vector::Zero(flat_.size());
  const int batch = ws.batch_;
  const int rows = detail::round_up(batch, detail::kPacketSize<S>);
  const int ld = ws.ld_;

  // delta of the output layer: dL/dy times the output activation's derivative
  const S* d = ws.output_grad_.data();
  int cur = 0;
  if (shape_.output == OutputActivation::kTanh) {
    const int out = shape_.outputs;
    auto y = ws.act_.back().topLeftCorner(rows, out).array();
    auto g = ws.output_grad_.topRows(rows).array();
    if (output_pull == S(0)) {
      ws.delta_[cur].block(0, 0, rows, out).array() = g * (S(1) - y.square());
    } else {
      ws.delta_[cur].block(0, 0, rows, out).array() = g * (S(1) - y.square()) + output_pull * y;
    }
    d = ws.delta_[cur].data();
  }

  for (int l = num_layers() - 1; l >= 0; --l) {
    const Layer& L = layers_[l];
    const S* x = l == 0 ? ws.input_.data() : ws.act_[l - 1].data();
    const S* w = flat_.data() + L.w_offset;

    // weight and bias gradients [dW db] = delta^T [x 1], over the real samples
    if (grad != nullptr) {
      S* gw = grad->data() + L.w_offset;
      if (L.out == 1) {
        S* dots = ws.delta_t_.data();
        detail::dot_columns(rows, L.in + 1, d, x, ld, dots);
        std::copy(dots, dots + L.in, gw);
        grad->data()[L.b_offset] = dots[L.in];
      } else {
        // the bias block follows the weight block as its column L.in, with the same leading
        // dimension
        S* dt = ws.delta_t_.data();
        detail::transpose_padded(rows, L.out, d, ld, dt, L.ldw);
        detail::gemm<S, false>(L.ldw, batch, L.in + 1, dt, L.ldw, x, ld,
                               detail::StoreEpilogue<S>{gw, L.ldw});
      }
    }

    // delta of the layer below: (delta W) masked by the ReLU derivative of its activation
    if (l > 0) {
      S* dn = ws.delta_[1 - cur].data();
      detail::gemm<S, false>(rows, L.out, L.in, d, ld, w, L.ldw,
                             detail::ReluMaskEpilogue<S>{dn, ld, ws.act_[l - 1].data(), ld});
      cur = 1 - cur;
      d = dn;
    } else if (in_count > 0) {
      // gradient at the network input, for the requested columns only
      S* gi = ws.input_grad_.data() + static_cast<std::ptrdiff_t>(in_begin) * ld;
      detail::gemm<S, false>(rows, L.out, in_count, d, ld,
                             w + static_cast<std::ptrdiff_t>(in_begin) * L.ldw, L.ldw,
                             detail::StoreEpilogue<S>{gi, ld});
    }
  }
}

template <class S>
bool Mlp<S>::operator==(const Mlp& other) const {
  return shape_ == other.shape_ && flat_.size() == other.flat_.size() &&
         std::memcmp(flat_.data(), other.flat_.data(),
                     sizeof(S) * static_cast<size_t>(flat_.size())) == 0;
}

template <class S>
void soft_update(Mlp<S>& target, const Mlp<S>& source, double tau) {
  RM_ASSERT(target.shape() == source.shape(), "soft_update: shapes differ");
  // theta' <- tau theta + (1 - tau) theta' (Lillicrap et al. 2016)
  const S t = static_cast<S>(tau);
  const S one_minus_t = static_cast<S>(1.0 - tau);
  S* dst = target.flat().data();
  const S* src = source.flat().data();
  const Eigen::Index n = target.flat().size();
  for (Eigen::Index i = 0; i < n; ++i) dst[i] = t * src[i] + one_minus_t * dst[i];
}

template class MlpWorkspace<float>;
template class MlpWorkspace<double>;
template class Mlp<float>;
template class Mlp<double>;
template void soft_update(Mlp<float>&, const Mlp<float>&, double);
template void soft_update(Mlp<double>&, const Mlp<double>&, double);

}  // namespace rampmerge::agent
