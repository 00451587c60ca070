#include "backend/nn/mlp.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "backend/base/error.h"
#include "backend/nn/parallel.h"

namespace s2c::nn {

// ---------------------------------------------------------------- MlpSpec

MlpSpec MlpSpec::make(int inputs, std::vector<int> hidden, int outputs, Activation hidden_act,
                      Activation output_act) {
  MlpSpec s;
  s.inputs = inputs;
  s.hidden = std::move(hidden);
  s.outputs = outputs;
  s.hidden_activations.assign(s.hidden.size(), hidden_act);
  s.output_activation = output_act;
  return s;
}

std::vector<int> MlpSpec::sizes() const {
  std::vector<int> s;
  s.push_back(inputs);
  s.insert(s.end(), hidden.begin(), hidden.end());
  s.push_back(outputs);
  return s;
}

Activation MlpSpec::activation(int l) const {
  if (l == layers() - 1) return output_activation;
  return hidden_activations[static_cast<size_t>(l)];
}

void MlpSpec::validate(const std::string& where) const {
  for (int w : sizes())
    if (w <= 0 || w > (1 << 24))
      throw_input(where, "sizes", describe(), "every width must be in [1, 16777216]");
  if (hidden_activations.size() != hidden.size())
    throw_input(where, "hidden_activations", std::to_string(hidden_activations.size()),
                "expected one per hidden layer (" + std::to_string(hidden.size()) + ")");
}

std::string MlpSpec::describe() const {
  std::ostringstream s;
  const auto w = sizes();
  for (size_t i = 0; i < w.size(); ++i) s << (i ? "-" : "") << w[i];
  s << " ";
  for (size_t i = 0; i < hidden_activations.size(); ++i) s << activation_name(hidden_activations[i]) << ",";
  s << activation_name(output_activation);
  return s.str();
}

// ---------------------------------------------------------------- MlpT

namespace {
[[noreturn]] void shape_error(const char* what, Eigen::Index got, Eigen::Index want) {
  std::ostringstream s;
  s << "s2c::nn::Mlp: " << what << " has " << got << ", expected " << want;
  throw std::invalid_argument(s.str());
}
}  // namespace

template <class T>
MlpT<T>::MlpT(const MlpSpec& spec) : spec_(spec) {
  spec_.validate();
  sizes_ = spec_.sizes();
  Eigen::Index n = 0;
  for (int l = 0; l < layers(); ++l) {
    offsets_.push_back(n);
    n += Eigen::Index(layer_outputs(l)) * layer_inputs(l) + layer_outputs(l);
  }
  max_width_ = *std::max_element(sizes_.begin(), sizes_.end());
  params_ = Vector::Zero(n);
  grads_ = Vector::Zero(n);
}

template <class T>
void MlpT<T>::init_orthogonal(Rng& rng, double hidden_gain, double output_gain) {
  for (int l = 0; l < layers(); ++l) {
    const int rows = layer_outputs(l), cols = layer_inputs(l);
    const int big = std::max(rows, cols), small = std::min(rows, cols);
    Eigen::MatrixXd g(big, small);
    for (Eigen::Index j = 0; j < g.cols(); ++j)
      for (Eigen::Index i = 0; i < g.rows(); ++i) g(i, j) = rng.normal();
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(big, small);
    const Eigen::MatrixXd r = qr.matrixQR().topRows(small).template triangularView<Eigen::Upper>();
    for (int j = 0; j < small; ++j)
      if (r(j, j) < 0) q.col(j) = -q.col(j);
    const double gain = (l == layers() - 1) ? output_gain : hidden_gain;
    if (rows < cols)
      weight(l) = (gain * q.transpose()).template cast<T>();
    else
      weight(l) = (gain * q).template cast<T>();
    bias(l).setZero();
  }
}

template <class T>
void MlpT<T>::init_fan_in_uniform(Rng& rng) {
  for (int l = 0; l < layers(); ++l) {
    const double bound = 1.0 / std::sqrt(double(layer_inputs(l)));
    auto w = weight(l);
    for (Eigen::Index j = 0; j < w.cols(); ++j)
      for (Eigen::Index i = 0; i < w.rows(); ++i) w(i, j) = T(rng.uniform(-bound, bound));
    auto b = bias(l);
    for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = T(rng.uniform(-bound, bound));
  }
}

template <class T>
void MlpT<T>::prepare(Workspace& ws, Eigen::Index batch) const {
  const int L = layers();
  bool ok = ws.batch_ == batch && ws.act_.size() == size_t(L) + 1 && ws.pre_.size() == size_t(L) &&
            ws.buf_[0].size() == Eigen::Index(max_width_) * batch;
  for (int l = 0; ok && l <= L; ++l) ok = ws.act_[size_t(l)].rows() == sizes_[size_t(l)];
  for (int l = 0; ok && l < L; ++l)
    ok = ws.pre_[size_t(l)].rows() == (activation_needs_input(spec_.activation(l)) ? layer_outputs(l) : 0);
  if (ok) return;
  ws.batch_ = batch;
  ws.act_.resize(size_t(L) + 1);
  ws.pre_.resize(size_t(L));
  for (int l = 0; l <= L; ++l) ws.act_[size_t(l)].resize(sizes_[size_t(l)], batch);
  for (int l = 0; l < L; ++l) {
    if (activation_needs_input(spec_.activation(l)))
      ws.pre_[size_t(l)].resize(layer_outputs(l), batch);
    else
      ws.pre_[size_t(l)].resize(0, batch);
  }
  ws.buf_[0].resize(Eigen::Index(max_width_) * batch);
  ws.buf_[1].resize(Eigen::Index(max_width_) * batch);
}

template <class T>
void MlpT<T>::forward_chunk(Workspace& ws, Eigen::Index c0, Eigen::Index n) const {
  for (int l = 0; l < layers(); ++l) {
    auto z = ws.act_[size_t(l) + 1].middleCols(c0, n);
    z.noalias() = weight(l) * ws.act_[size_t(l)].middleCols(c0, n);
    z.colwise() += bias(l);
    const Activation a = spec_.activation(l);
    if (activation_needs_input(a)) ws.pre_[size_t(l)].middleCols(c0, n) = z;
    activate(a, z, z);
  }
}

template <class T>
const typename MlpT<T>::Matrix& MlpT<T>::forward(const MatrixCRef& X, Workspace& ws) const {
  if (X.rows() != inputs()) shape_error("forward input rows", X.rows(), inputs());
  const Eigen::Index B = X.cols();
  prepare(ws, B);
  const int k = detail::chunks_for(B);
  detail::run_chunks(k, [&](int i) {
    Eigen::Index c0, n;
    detail::chunk_range(B, k, i, c0, n);
    ws.act_[0].middleCols(c0, n) = X.middleCols(c0, n);
    forward_chunk(ws, c0, n);
  });
  return ws.act_.back();
}

template <class T>
void MlpT<T>::backward_chunk(Workspace& ws, const MatrixCRef& dY, Eigen::Index c0, Eigen::Index n, T* grad,
                             Matrix* dX) const {
  T* cur = ws.buf_[0].data() + c0 * max_width_;
  T* nxt = ws.buf_[1].data() + c0 * max_width_;
  {
    MatrixMap d(cur, outputs(), n);
    d = dY.middleCols(c0, n);
  }
  for (int l = layers() - 1; l >= 0; --l) {
    const int out = layer_outputs(l), in = layer_inputs(l);
    MatrixMap d(cur, out, n);
    const Activation a = spec_.activation(l);
    const Matrix& zsrc = activation_needs_input(a) ? ws.pre_[size_t(l)] : ws.act_[size_t(l) + 1];
    scale_by_derivative(a, zsrc.middleCols(c0, n), ws.act_[size_t(l) + 1].middleCols(c0, n), d);
    if (grad) {
      MatrixMap gw(grad + weight_offset(l), out, in);
      gw.noalias() += d * ws.act_[size_t(l)].middleCols(c0, n).transpose();
      VectorMap gb(grad + bias_offset(l), out);
      gb.noalias() += d.rowwise().sum();
    }
    if (l > 0) {
      MatrixMap dn(nxt, in, n);
      dn.noalias() = weight(l).transpose() * d;
      std::swap(cur, nxt);
    } else if (dX) {
      dX->middleCols(c0, n).noalias() = weight(0).transpose() * d;
    }
  }
}

template <class T>
void MlpT<T>::backward_into(Workspace& ws, const MatrixCRef& dY, T* grad, Matrix* dX) const {
  const Eigen::Index B = ws.batch_;
  if (ws.act_.size() != size_t(layers()) + 1 || ws.act_[0].rows() != inputs())
    throw std::invalid_argument("s2c::nn::Mlp::backward: workspace holds no forward pass of this network");
  if (dY.rows() != outputs()) shape_error("backward dY rows", dY.rows(), outputs());
  if (dY.cols() != B) shape_error("backward dY columns", dY.cols(), B);
  if (dX) dX->resize(inputs(), B);
  const int k = detail::chunks_for(B);
  if (grad && k > 1) {
    ws.chunk_grads_.resize(size_t(k) - 1);
    for (auto& g : ws.chunk_grads_) g.setZero(num_params());
  }
  detail::run_chunks(k, [&](int i) {
    Eigen::Index c0, n;
    detail::chunk_range(B, k, i, c0, n);
    T* g = grad ? (i == 0 ? grad : ws.chunk_grads_[size_t(i) - 1].data()) : nullptr;
    backward_chunk(ws, dY, c0, n, g, dX);
  });
  if (grad && k > 1) {
    VectorMap g(grad, num_params());
    for (int i = 1; i < k; ++i) g += ws.chunk_grads_[size_t(i) - 1];
  }
}

template <class T>
void MlpT<T>::jvp_chunk(Workspace& ws, const T* v, Eigen::Index c0, Eigen::Index n) const {
  T* cur = ws.buf_[0].data() + c0 * max_width_;
  T* prev = ws.buf_[1].data() + c0 * max_width_;
  for (int l = 0; l < layers(); ++l) {
    const int out = layer_outputs(l), in = layer_inputs(l);
    MatrixMap s(cur, out, n);
    s.noalias() = ConstMatrixMap(v + weight_offset(l), out, in) * ws.act_[size_t(l)].middleCols(c0, n);
    if (l > 0) s.noalias() += weight(l) * MatrixMap(prev, in, n);
    s.colwise() += ConstVectorMap(v + bias_offset(l), out);
    const Activation a = spec_.activation(l);
    const Matrix& zsrc = activation_needs_input(a) ? ws.pre_[size_t(l)] : ws.act_[size_t(l) + 1];
    scale_by_derivative(a, zsrc.middleCols(c0, n), ws.act_[size_t(l) + 1].middleCols(c0, n), s);
    std::swap(cur, prev);
  }
  ws.tangent_.middleCols(c0, n) = MatrixMap(prev, outputs(), n);
}

template <class T>
const typename MlpT<T>::Matrix& MlpT<T>::jvp(Workspace& ws, const VectorCRef& v) const {
  if (ws.act_.size() != size_t(layers()) + 1 || ws.act_[0].rows() != inputs())
    throw std::invalid_argument("s2c::nn::Mlp::jvp: workspace holds no forward pass of this network");
  if (v.size() != num_params()) shape_error("jvp direction size", v.size(), num_params());
  const Eigen::Index B = ws.batch_;
  ws.tangent_.resize(outputs(), B);
  const int k = detail::chunks_for(B);
  detail::run_chunks(k, [&](int i) {
    Eigen::Index c0, n;
    detail::chunk_range(B, k, i, c0, n);
    jvp_chunk(ws, v.data(), c0, n);
  });
  return ws.tangent_;
}

template <class T>
void MlpT<T>::prepare(SingleWorkspace& ws) const {
  const int L = layers();
  ws.act_.resize(size_t(L) + 1);
  ws.pre_.resize(size_t(L));
  ws.act_[0].resize(0);
  for (int l = 0; l < L; ++l) {
    ws.act_[size_t(l) + 1].resize(layer_outputs(l));
    ws.pre_[size_t(l)].resize(activation_needs_input(spec_.activation(l)) ? layer_outputs(l) : 0);
  }
  ws.buf_[0].resize(max_width_);
  ws.buf_[1].resize(max_width_);
  ws.dx_.resize(inputs());
}

template <class T>
const typename MlpT<T>::Vector& MlpT<T>::forward1(const VectorCRef& x, SingleWorkspace& ws) const {
  if (x.size() != inputs()) shape_error("forward1 input size", x.size(), inputs());
  const int L = layers();
  bool ok = ws.act_.size() == size_t(L) + 1 && ws.dx_.size() == inputs() && ws.buf_[0].size() == max_width_;
  for (int l = 0; ok && l < L; ++l)
    ok = ws.act_[size_t(l) + 1].size() == layer_outputs(l) &&
         ws.pre_[size_t(l)].size() == (activation_needs_input(spec_.activation(l)) ? layer_outputs(l) : 0);
  if (!ok) prepare(ws);
  for (int l = 0; l < L; ++l) {
    Vector& z = ws.act_[size_t(l) + 1];
    if (l == 0)
      z.noalias() = weight(0) * x;
    else
      z.noalias() = weight(l) * ws.act_[size_t(l)];
    z += bias(l);
    const Activation a = spec_.activation(l);
    if (activation_needs_input(a)) ws.pre_[size_t(l)] = z;
    activate(a, z, z);
  }
  return ws.act_.back();
}

template <class T>
const typename MlpT<T>::Vector& MlpT<T>::input_gradient1(const VectorCRef& x, const VectorCRef& w,
                                                         SingleWorkspace& ws) const {
  forward1(x, ws);
  return backward1(w, ws);
}

template <class T>
const typename MlpT<T>::Vector& MlpT<T>::backward1(const VectorCRef& w, SingleWorkspace& ws) const {
  if (w.size() != outputs()) shape_error("backward1 weight size", w.size(), outputs());
  if (ws.act_.size() != size_t(layers()) + 1) shape_error("backward1 before forward1: workspace layers", Eigen::Index(ws.act_.size()), layers() + 1);
  T* cur = ws.buf_[0].data();
  T* nxt = ws.buf_[1].data();
  VectorMap(cur, outputs()) = w;
  for (int l = layers() - 1; l >= 0; --l) {
    VectorMap d(cur, layer_outputs(l));
    const Activation a = spec_.activation(l);
    const Vector& zsrc = activation_needs_input(a) ? ws.pre_[size_t(l)] : ws.act_[size_t(l) + 1];
    scale_by_derivative(a, zsrc, ws.act_[size_t(l) + 1], d);
    if (l > 0) {
      VectorMap(nxt, layer_inputs(l)).noalias() = weight(l).transpose() * d;
      std::swap(cur, nxt);
    } else {
      ws.dx_.noalias() = weight(0).transpose() * d;
    }
  }
  return ws.dx_;
}

template <class T>
void polyak_update(MlpT<T>& target, const MlpT<T>& source, T tau) {
  if (target.num_params() != source.num_params())
    shape_error("polyak_update source parameters", source.num_params(), target.num_params());
  target.params() = (T(1) - tau) * target.params() + tau * source.params();
}

template class MlpT<float>;
template class MlpT<double>;
template void polyak_update<float>(MlpT<float>&, const MlpT<float>&, float);
template void polyak_update<double>(MlpT<double>&, const MlpT<double>&, double);

}  // namespace s2c::nn
