#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/rng.hpp"

namespace rampmerge::agent {

// The activation of an MLP's output layer (hidden layers are always ReLU).
enum class OutputActivation { kLinear, kTanh };

// The architecture of an MLP: inputs -> hidden... -> outputs.
struct MlpShape {
  int inputs = 1;
  std::vector<int> hidden{30, 30};
  int outputs = 1;
  OutputActivation output = OutputActivation::kLinear;

  bool operator==(const MlpShape&) const = default;
};

// The shape as text, e.g. "7 -> 30 -> 30 -> 1 (linear)", for messages.
std::string to_string(const MlpShape& shape);

template <class S>
class Mlp;

// Buffers for one batched pass through an Mlp: the input, every layer's activation, the gradient
// at the output and at the input, and backward scratch. Allocated once; no pass allocates.
//
// Matrices are batch-major: row j is sample j. Rows from batch() up to the next multiple of the
// SIMD width are padding; set_batch() keeps them zero so that they never reach a gradient.
template <class S>
class MlpWorkspace {
 public:
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using MatrixMap = Eigen::Map<Matrix, Eigen::Unaligned, Eigen::OuterStride<>>;
  using ConstMatrixMap = Eigen::Map<const Matrix, Eigen::Unaligned, Eigen::OuterStride<>>;

  // Buffers for batches of up to max_batch samples. Precondition: max_batch >= 1.
  MlpWorkspace(const MlpShape& shape, int max_batch);

  // The number of samples of the next pass, in [1, max_batch()]. Zeroes the padding rows of
  // input() and output_grad().
  void set_batch(int batch);
  int batch() const { return batch_; }
  int max_batch() const { return max_batch_; }

  // The input of the next forward pass (batch x inputs); the caller fills it.
  MatrixMap input() { return map(input_, input_.cols() - 1); }
  ConstMatrixMap input() const { return cmap(input_, input_.cols() - 1); }
  // The output of the last forward pass (batch x outputs), after the output activation.
  ConstMatrixMap output() const { return cmap(act_.back(), act_.back().cols() - 1); }
  // The activation of layer l (batch x width), l = 0 for the first hidden layer.
  ConstMatrixMap activation(int l) const { return cmap(act_[l], act_[l].cols() - 1); }
  // dLoss/dOutput for the next backward pass (batch x outputs); the caller fills it.
  MatrixMap output_grad() { return map(output_grad_, output_grad_.cols()); }
  // dLoss/dInput from the last backward pass (batch x inputs), for the columns it was asked for.
  ConstMatrixMap input_grad() const { return cmap(input_grad_, input_grad_.cols()); }

  // Raw column-major storage with leading dimension ld(); for the agent's zero-copy plumbing.
  int ld() const { return ld_; }
  S* input_data() { return input_.data(); }
  const S* output_data() const { return act_.back().data(); }
  S* output_grad_data() { return output_grad_.data(); }
  const S* input_grad_data() const { return input_grad_.data(); }

 private:
  friend class Mlp<S>;

  MatrixMap map(Matrix& m, Eigen::Index cols) {
    return MatrixMap(m.data(), batch_, cols, Eigen::OuterStride<>(ld_));
  }
  ConstMatrixMap cmap(const Matrix& m, Eigen::Index cols) const {
    return ConstMatrixMap(m.data(), batch_, cols, Eigen::OuterStride<>(ld_));
  }

  int max_batch_ = 0;
  int batch_ = 0;
  int ld_ = 0;  // rows allocated: max_batch rounded up to the SIMD width
  // The input and every activation carry one more column of ones, so that the weight-gradient
  // product yields the bias gradient too.
  Matrix input_;             // ld x (inputs + 1)
  std::vector<Matrix> act_;  // per layer, ld x (width + 1)
  Matrix output_grad_;       // ld x outputs
  Matrix input_grad_;        // ld x inputs
  Matrix delta_[2];          // ld x widest layer: backward ping-pong
  Matrix delta_t_;  // widest layer (padded) x ld: a delta transposed for the weight gradient
};

// A fully connected network with ReLU hidden layers and a linear or tanh output layer, with
// analytic backpropagation (batched) and a single-sample forward pass.
//
// Parameters live in one flat, SIMD-padded vector (flat()), so that Adam and soft target updates
// are one loop each. Padding entries are zero and stay zero under training: their gradients are
// exactly zero. weight(l) and bias(l) are the logical views. The scalar type is a template
// parameter so that gradient checks can run in double; training uses the agent's choice.
template <class S>
class Mlp {
 public:
  using Scalar = S;
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using MatrixMap = Eigen::Map<Matrix, Eigen::Unaligned, Eigen::OuterStride<>>;
  using ConstMatrixMap = Eigen::Map<const Matrix, Eigen::Unaligned, Eigen::OuterStride<>>;
  using VectorMap = Eigen::Map<Vector>;
  using ConstVectorMap = Eigen::Map<const Vector>;
  using Workspace = MlpWorkspace<S>;

  // A network with every parameter zero. Precondition: every width >= 1.
  explicit Mlp(const MlpShape& shape);

  // A network initialised as in Lillicrap et al. 2016: weights and biases of hidden layers from
  // U[-1/sqrt(fan_in), 1/sqrt(fan_in)], of the output layer from U[-3e-3, 3e-3]. Draws layer by
  // layer, each weight matrix column by column, then its bias.
  Mlp(const MlpShape& shape, Rng& rng);

  const MlpShape& shape() const { return shape_; }
  int num_layers() const { return static_cast<int>(layers_.size()); }
  int layer_inputs(int l) const { return layers_[l].in; }
  int layer_outputs(int l) const { return layers_[l].out; }

  // Logical views of layer l's weights (outputs x inputs) and bias (outputs).
  MatrixMap weight(int l);
  ConstMatrixMap weight(int l) const;
  VectorMap bias(int l);
  ConstVectorMap bias(int l) const;

  // The padded parameter storage (and gradients use the same layout).
  Vector& flat() { return flat_; }
  const Vector& flat() const { return flat_; }
  // A zero vector in the layout of flat(), for gradients.
  Vector zero_like() const { return Vector::Zero(flat_.size()); }

  // The number of logical parameters (weights and biases, no padding).
  int num_parameters() const;
  // Copies the logical parameters of a flat()-layout vector, layer by layer (weights column by
  // column, then the bias), into out (size num_parameters()), or back.
  void pack(const Vector& padded, std::span<S> out) const;
  void unpack(std::span<const S> in, Vector& padded) const;

  // Draws the parameters again, as the constructor with an Rng does.
  void init_lillicrap(Rng& rng);

  // Single-sample forward pass: out (outputs) = net(in (inputs)). scratch is resized once to
  // 2 x the widest layer and then reused.
  void forward_one(std::span<const S> in, std::span<S> out, Vector& scratch) const;

  // A workspace for this network's shape and batches up to max_batch.
  Workspace make_workspace(int max_batch) const { return Workspace(shape_, max_batch); }

  // Batched forward pass over ws.batch() samples of ws.input(); fills every activation.
  void forward(Workspace& ws) const;

  // Backward pass from ws.output_grad() (dLoss/dOutput), after forward(ws) on the same input.
  // If grad is non-null, writes dLoss/dParameters into it (layout of flat(); overwritten, not
  // accumulated). Writes dLoss/dInput into columns [in_begin, in_begin + in_count) of
  // ws.input_grad(). For a tanh output, output_pull adds output_pull * y to the gradient at the
  // output pre-activation z, the gradient of output_pull * sum(log cosh z): a pull towards z = 0
  // that does not vanish when tanh saturates (0: none, the plain backward pass).
  void backward(Workspace& ws, Vector* grad, int in_begin = 0, int in_count = 0,
                S output_pull = S(0)) const;

  // Bitwise equality of shapes and parameters.
  bool operator==(const Mlp& other) const;

 private:
  struct Layer {
    int in = 0;
    int out = 0;
    int ldw = 0;       // leading dimension of the weight block: out padded, or 1 if out == 1
    int w_offset = 0;  // into flat_
    int b_offset = 0;
  };

  MlpShape shape_;
  std::vector<Layer> layers_;
  Vector flat_;
};

// Soft target update (Lillicrap et al. 2016): target <- tau * source + (1 - tau) * target.
// Precondition: same shape.
template <class S>
void soft_update(Mlp<S>& target, const Mlp<S>& source, double tau);

extern template class MlpWorkspace<float>;
extern template class MlpWorkspace<double>;
extern template class Mlp<float>;
extern template class Mlp<double>;
extern template void soft_update(Mlp<float>&, const Mlp<float>&, double);
extern template void soft_update(Mlp<double>&, const Mlp<double>&, double);

}  // namespace rampmerge::agent
