// Reward penalty (Nom): play continues through violations and each violation
// step costs `penalty` reward: r <- r - penalty * c.
#pragma once

#include "training/safe/method.h"

namespace s2c::safe {
std::unique_ptr<SafeMethod> make_nom_method(const NomConfig& c);
}
