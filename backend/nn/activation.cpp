#include "backend/nn/activation.h"

#include "backend/base/error.h"

namespace s2c::nn {

const char* activation_name(Activation a) {
  switch (a) {
    case Activation::identity: return "identity";
    case Activation::relu: return "relu";
    case Activation::elu: return "elu";
    case Activation::tanh: return "tanh";
    case Activation::sin: return "sin";
  }
  return "?";
}

Activation parse_activation(const std::string& name, const std::string& where) {
  for (Activation a : {Activation::identity, Activation::relu, Activation::elu, Activation::tanh, Activation::sin})
    if (name == activation_name(a)) return a;
  throw_input(where, "activation", name, "expected one of identity, relu, elu, tanh, sin");
}

}  // namespace s2c::nn
