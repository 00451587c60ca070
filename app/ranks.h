// The error rule of the data-parallel commands (`mpirun -np K s2c train` /
// `synthesize`): settings and the resume state are checked the same way on
// every rank, before any rank writes, so an InputError is raised on all of
// them at once; rank 0 reports it (exit 2), the others leave quietly.
#pragma once

#include "app/commands.h"
#include "backend/base/error.h"
#include "backend/dist/dist.h"

namespace s2c::app {

// Runs f(); false on a rank other than 0 that left through an InputError (the
// caller returns), which rank 0 rethrows.
template <class F>
bool run_on_every_rank(bool root, F&& f) {
  try {
    f();
  } catch (const InputError&) {
    if (dist::active()) {
      dist::stop_together();
      if (!root) {
        set_exit_code(2);
        return false;
      }
    }
    throw;
  }
  return true;
}

}  // namespace s2c::app
