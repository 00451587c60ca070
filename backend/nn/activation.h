// Element-wise activation functions of the MLP and their derivatives.
//
// Every derivative except sin's is computed from the layer's *output* y, so a
// forward pass only has to keep outputs (pre-activations are kept for sin):
//   identity  y = x                      y' = 1
//   relu      y = max(x, 0)              y' = [y > 0]
//   elu       y = x (x > 0), e^x − 1     y' = 1 (x > 0), e^x = min(y, 0) + 1
//   tanh      y = tanh x                 y' = 1 − y²
//   sin       y = sin x                  y' = cos x
#pragma once

#include "backend/nn/eigen.h"

#include <string>

namespace s2c::nn {

enum class Activation { identity, relu, elu, tanh, sin };

// "identity", "relu", "elu", "tanh", "sin".
const char* activation_name(Activation a);
// Inverse of activation_name; throws InputError naming `where` for other text.
Activation parse_activation(const std::string& name, const std::string& where = "activation");

// True when the derivative needs the pre-activation x (only sin).
inline bool activation_needs_input(Activation a) { return a == Activation::sin; }

// y = f(x), element-wise; x and y may be the same object (in place).
template <class XExpr, class YExpr>
void activate(Activation a, const XExpr& x, YExpr&& y) {
  using T = typename std::decay_t<YExpr>::Scalar;
  switch (a) {
    case Activation::identity:
      if (static_cast<const void*>(x.data()) != static_cast<const void*>(y.data())) y = x;
      break;
    case Activation::relu:
      y = x.array().max(T(0)).matrix();
      break;
    case Activation::elu:
      // max(x, 0) + expm1(min(x, 0)): branch-free and vectorized.
      y = (x.array().max(T(0)) + x.array().min(T(0)).exp() - T(1)).matrix();
      break;
    case Activation::tanh:
      y = x.array().tanh().matrix();
      break;
    case Activation::sin:
      y = x.array().sin().matrix();
      break;
  }
}

// d ← d ⊙ f'(x), with y = f(x) the output of the same forward pass (x is read
// only for sin).
template <class XExpr, class YExpr, class DExpr>
void scale_by_derivative(Activation a, const XExpr& x, const YExpr& y, DExpr&& d) {
  using T = typename std::decay_t<DExpr>::Scalar;
  switch (a) {
    case Activation::identity:
      break;
    case Activation::relu:
      d.array() *= (y.array() > T(0)).template cast<T>();
      break;
    case Activation::elu:
      d.array() *= y.array().min(T(0)) + T(1);
      break;
    case Activation::tanh:
      d.array() *= T(1) - y.array().square();
      break;
    case Activation::sin:
      d.array() *= x.array().cos();
      break;
  }
}

}  // namespace s2c::nn
