// Early termination (ET): the training episode ends at a violation. This is
// the safety-critical game itself (absorbing +-rho), trained without a filter.
#pragma once

#include "training/safe/method.h"

namespace s2c::safe {
std::unique_ptr<SafeMethod> make_et_method();
}
