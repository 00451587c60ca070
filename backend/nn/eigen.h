// Includes Eigen for backend/nn. GCC 12 with -march=native (AVX-512) reports
// false "(may be) used uninitialized" warnings inside its own intrinsics headers
// when Eigen's matrix products are inlined; with -Werror they would stop the
// build, so they are silenced for Eigen's code only (not ours).
#pragma once

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Core>
#include <Eigen/QR>
#pragma GCC diagnostic pop
