// Regression losses with their gradients (critics, value functions).
//
// Both average over every element of pred (N = rows × cols):
//   mse:   L = (1/N) Σ (p − t)²,                 dL/dp = 2 (p − t) / N
//   huber: L = (1/N) Σ h_δ(p − t),  h_δ(x) = ½x² for |x| ≤ δ, δ(|x| − ½δ) beyond
//          (torch.nn.functional.huber_loss),     dL/dp = clamp(p − t, ±δ) / N
// The sum is accumulated in double.
#pragma once

#include "backend/nn/eigen.h"

namespace s2c::nn {

template <class T>
using MatrixT = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

// Mean squared error; writes dL/dpred to *grad (resized) when grad is not null.
template <class T>
T mse_loss(const Eigen::Ref<const MatrixT<T>>& pred, const Eigen::Ref<const MatrixT<T>>& target,
           MatrixT<T>* grad = nullptr);

// Mean Huber loss with threshold delta > 0; gradient as mse_loss.
template <class T>
T huber_loss(const Eigen::Ref<const MatrixT<T>>& pred, const Eigen::Ref<const MatrixT<T>>& target, T delta,
             MatrixT<T>* grad = nullptr);

}  // namespace s2c::nn
