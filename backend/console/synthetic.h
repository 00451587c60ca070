// A deploy folder with networks of the deployed sizes and random weights:
// for `s2c bench console` and the console tests, never for trials. It holds
// one checkpoint with both seats' policies (512-256-128 ELU, the paper's
// policy size) and a stage-1 filter (critics, fallback and adversary, 3 x 256
// ELU), listed as methods "synthetic" (behind the filter) and "synthetic-raw"
// (identity filter).
#pragma once

#include <cstdint>
#include <string>

#include "backend/console/methods.h"

namespace s2c::console {

void write_synthetic_deploy(const std::string& dir, const MethodContext& ctx, uint64_t seed = 1);

}  // namespace s2c::console
