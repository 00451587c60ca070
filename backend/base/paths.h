// Where s2c finds its assets (MJCF models, experiment configs, LCM types).
//
// Order: $S2C_ASSETS; the source tree of the build tree the running binary
// sits in (found through the build tree's `s2c-source-dir` file, so nothing
// of the build machine is compiled in); the installed data folder
// (share/s2c/assets); ./assets.
#pragma once

#include <string>

namespace s2c {

// Absolute path of the assets folder; throws InputError when none is found.
const std::string& assets_dir();
// assets_dir() + "/" + relative.
std::string asset_path(const std::string& relative);

}  // namespace s2c
