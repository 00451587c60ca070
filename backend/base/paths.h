// Where s2c finds its assets (MJCF models, experiment configs, LCM types).
//
// Order: $S2C_ASSETS; the source tree the binary was built from; the
// installed data folder (share/s2c/assets); ./assets.
#pragma once

#include <string>

namespace s2c {

// Absolute path of the assets folder; throws InputError when none is found.
const std::string& assets_dir();
// assets_dir() + "/" + relative.
std::string asset_path(const std::string& relative);

}  // namespace s2c
