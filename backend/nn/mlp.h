// Multi-layer perceptron on Eigen: batched forward/backward, a forward-mode
// Jacobian-vector product w.r.t. the parameters, and an allocation-free
// single-sample path.
//
// Layout. A batch is a matrix with one sample per *column* (features × B,
// column-major, so each sample is contiguous). Layer l computes
//   Z_l = W_l A_{l-1} + b_l,  A_l = f_l(Z_l),  A_0 = X,  Y = A_L,
// W_l is (out × in). All parameters live in one flat vector params():
// for l = 0..L-1 the column-major W_l followed by b_l (weight_offset(l),
// bias_offset(l)); grads() has the same size and layout. weight(l)/bias(l)
// are Eigen::Map views into params(), made on each call (copying an MlpT
// copies the vectors; no view dangles).
//
// Backward (reverse mode): given dL/dY, accumulates dL/dθ (+=) and optionally
// returns dL/dX:  D_L = dL/dY;  for l = L..1: G = D_l ⊙ f_l'(Z_l),
// dW_l += G A_{l-1}ᵀ, db_l += G 1, D_{l-1} = W_lᵀ G.
//
// JVP (forward mode, w.r.t. the parameters): for a direction v in parameter
// space (same layout as params(), split into V_l, v_l), computes
// J v = d Y(θ + t v)/dt at t = 0 for every sample of the last forward pass:
//   T_0 = 0;  S_l = V_l A_{l-1} + W_l T_{l-1} + v_l;  T_l = f_l'(Z_l) ⊙ S_l;  Jv = T_L.
// With backward this gives exact Gauss-Newton / Fisher-vector products
// Jᵀ M J v (see fisher.h) without forming J.
//
// Threads. A const MlpT is safe to use from several threads at once as long
// as each thread has its own Workspace / SingleWorkspace. Batched passes split
// their batch over s2c::nn::threads() (parallel.h).
//
// MlpT<float> (alias Mlp) is the production type; MlpT<double> (MlpD) runs the
// same code in double precision for finite-difference tests and references.
#pragma once

#include "backend/nn/eigen.h"

#include <string>
#include <vector>

#include "backend/base/rng.h"
#include "backend/nn/activation.h"

namespace s2c::nn {

// Shape of an MLP: inputs → hidden[0] → ... → outputs.
struct MlpSpec {
  int inputs = 0;
  std::vector<int> hidden;
  int outputs = 0;
  std::vector<Activation> hidden_activations;  // one per hidden layer
  Activation output_activation = Activation::identity;

  // Same activation on every hidden layer.
  static MlpSpec make(int inputs, std::vector<int> hidden, int outputs, Activation hidden_act,
                      Activation output_act = Activation::identity);
  int layers() const { return static_cast<int>(hidden.size()) + 1; }
  // Widths: inputs, hidden..., outputs (layers() + 1 numbers).
  std::vector<int> sizes() const;
  // Activation applied after layer l (0-based; the last one is the output's).
  Activation activation(int l) const;
  // Throws InputError (naming `where`) for non-positive widths or a wrong
  // number of hidden activations.
  void validate(const std::string& where = "mlp") const;
  // "62-512-256-128-12 elu,elu,elu,identity"
  std::string describe() const;
  bool operator==(const MlpSpec&) const = default;
};

template <class T>
class MlpT {
 public:
  using Scalar = T;
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using MatrixMap = Eigen::Map<Matrix>;
  using ConstMatrixMap = Eigen::Map<const Matrix>;
  using VectorMap = Eigen::Map<Vector>;
  using ConstVectorMap = Eigen::Map<const Vector>;
  using MatrixCRef = Eigen::Ref<const Matrix>;
  using VectorCRef = Eigen::Ref<const Vector>;

  // Buffers of one batched forward pass (kept for backward and jvp). Sized on
  // first use, reused while the batch size stays the same.
  class Workspace {
   public:
    Workspace() = default;
    // The batch size of the last forward pass (0 before any).
    Eigen::Index batch() const { return batch_; }
    // Output of the last forward pass (outputs × batch).
    const Matrix& output() const { return act_.back(); }
    // Activations A_l of the last forward pass, l = 0 (input copy) .. L.
    const Matrix& activation(int l) const { return act_[static_cast<size_t>(l)]; }
    // Result of the last jvp (outputs × batch).
    const Matrix& jvp_output() const { return tangent_; }

   private:
    friend class MlpT;
    Eigen::Index batch_ = 0;
    std::vector<Matrix> act_;   // act_[0] = X, act_[l+1] = A_{l+1}
    std::vector<Matrix> pre_;   // Z_l, kept only where the activation needs it
    Vector buf_[2];             // backward / jvp scratch, max width × batch
    std::vector<Vector> chunk_grads_;  // parameter gradients of chunks 1..K-1
    Matrix tangent_;
  };

  // Preallocated buffers for the single-sample path: after construction no
  // call of forward1 / input_gradient1 allocates.
  class SingleWorkspace {
   public:
    SingleWorkspace() = default;
    explicit SingleWorkspace(const MlpT& net) { net.prepare(*this); }
    const Vector& output() const { return act_.back(); }
    const Vector& input_gradient() const { return dx_; }

   private:
    friend class MlpT;
    std::vector<Vector> act_;  // act_[l] = A_l for l >= 1; act_[0] unused
    std::vector<Vector> pre_;
    Vector buf_[2];
    Vector dx_;
  };

  MlpT() = default;
  // Parameters zero; call an init_* function.
  explicit MlpT(const MlpSpec& spec);

  const MlpSpec& spec() const { return spec_; }
  int inputs() const { return spec_.inputs; }
  int outputs() const { return spec_.outputs; }
  int layers() const { return spec_.layers(); }
  // Input and output width of layer l.
  int layer_inputs(int l) const { return sizes_[static_cast<size_t>(l)]; }
  int layer_outputs(int l) const { return sizes_[static_cast<size_t>(l) + 1]; }
  Eigen::Index num_params() const { return params_.size(); }

  Vector& params() { return params_; }
  const Vector& params() const { return params_; }
  Vector& grads() { return grads_; }
  const Vector& grads() const { return grads_; }
  void zero_grad() { grads_.setZero(); }

  Eigen::Index weight_offset(int l) const { return offsets_[static_cast<size_t>(l)]; }
  Eigen::Index bias_offset(int l) const {
    return offsets_[static_cast<size_t>(l)] + Eigen::Index(layer_outputs(l)) * layer_inputs(l);
  }
  MatrixMap weight(int l) { return MatrixMap(params_.data() + weight_offset(l), layer_outputs(l), layer_inputs(l)); }
  ConstMatrixMap weight(int l) const {
    return ConstMatrixMap(params_.data() + weight_offset(l), layer_outputs(l), layer_inputs(l));
  }
  VectorMap bias(int l) { return VectorMap(params_.data() + bias_offset(l), layer_outputs(l)); }
  ConstVectorMap bias(int l) const { return ConstVectorMap(params_.data() + bias_offset(l), layer_outputs(l)); }
  MatrixMap weight_grad(int l) { return MatrixMap(grads_.data() + weight_offset(l), layer_outputs(l), layer_inputs(l)); }
  VectorMap bias_grad(int l) { return VectorMap(grads_.data() + bias_offset(l), layer_outputs(l)); }

  // Orthogonal weights (QR of a Gaussian matrix, signs fixed by diag R, as
  // torch.nn.init.orthogonal_) times `hidden_gain` for hidden layers and
  // `output_gain` for the last layer; biases zero. PPO: √2, 0.01 / 1.0.
  void init_orthogonal(Rng& rng, double hidden_gain = 1.4142135623730951, double output_gain = 1.0);
  // torch.nn.Linear's default: W and b uniform in ±1/√fan_in.
  void init_fan_in_uniform(Rng& rng);

  // Batched forward: X is inputs × B; returns the outputs × B result (also
  // ws.output()). Keeps what backward and jvp need in ws.
  const Matrix& forward(const MatrixCRef& X, Workspace& ws) const;

  // Reverse mode after forward(X, ws): dY is outputs × B (dL/dY). Adds dL/dθ
  // to grad[0 .. num_params()) when grad is not null; writes dL/dX
  // (inputs × B) to *dX when dX is not null.
  void backward_into(Workspace& ws, const MatrixCRef& dY, T* grad, Matrix* dX = nullptr) const;
  // backward_into with grad = grads().data().
  void backward(Workspace& ws, const MatrixCRef& dY, Matrix* dX = nullptr) {
    backward_into(ws, dY, grads_.data(), dX);
  }

  // Forward-mode J v after forward(X, ws): v has num_params() entries (same
  // layout as params()); returns dY/dθ · v, outputs × B (also ws.jvp_output()).
  const Matrix& jvp(Workspace& ws, const VectorCRef& v) const;

  // Single sample, no allocation: returns f(x) (outputs), also ws.output().
  const Vector& forward1(const VectorCRef& x, SingleWorkspace& ws) const;
  // Single sample: runs forward1 and returns (dY/dx)ᵀ w (inputs), e.g. the
  // gradient of a scalar critic w.r.t. its input for w = [1]. No allocation.
  const Vector& input_gradient1(const VectorCRef& x, const VectorCRef& w, SingleWorkspace& ws) const;
  // The same gradient for the sample of the last forward1 on ws (no forward
  // pass: reuses the activations ws keeps). Call only after forward1(x, ws).
  const Vector& backward1(const VectorCRef& w, SingleWorkspace& ws) const;

  // Sizes ws for this network (done automatically; call to preallocate).
  void prepare(SingleWorkspace& ws) const;

  // The same network in another precision (spec, params and grads converted).
  template <class U>
  MlpT<U> cast() const {
    MlpT<U> out(spec_);
    out.params() = params_.template cast<U>();
    out.grads() = grads_.template cast<U>();
    return out;
  }

 private:
  void prepare(Workspace& ws, Eigen::Index batch) const;
  void forward_chunk(Workspace& ws, Eigen::Index c0, Eigen::Index n) const;
  void backward_chunk(Workspace& ws, const MatrixCRef& dY, Eigen::Index c0, Eigen::Index n, T* grad,
                      Matrix* dX) const;
  void jvp_chunk(Workspace& ws, const T* v, Eigen::Index c0, Eigen::Index n) const;

  MlpSpec spec_;
  std::vector<int> sizes_;
  std::vector<Eigen::Index> offsets_;
  int max_width_ = 0;
  Vector params_, grads_;
};

using Mlp = MlpT<float>;
using MlpD = MlpT<double>;

// target ← (1 − τ) target + τ source, on the flat parameter vectors (SAC's
// Polyak averaging). Shapes must match.
template <class T>
void polyak_update(MlpT<T>& target, const MlpT<T>& source, T tau);

extern template class MlpT<float>;
extern template class MlpT<double>;

}  // namespace s2c::nn
