// S2C: plain IPPO inside the filtered game. The filter is part of the
// dynamics (the trainer wraps each seat with the stage-1 filter); the task
// policy is never told it exists and sees no cost.
#pragma once

#include "training/safe/method.h"

namespace s2c::safe {
std::unique_ptr<SafeMethod> make_s2c_method();
}
