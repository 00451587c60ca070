#include "backend/base/paths.h"

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "backend/base/error.h"

namespace s2c {

const std::string& assets_dir() {
  static const std::string dir = [] {
    namespace fs = std::filesystem;
    std::vector<std::string> candidates;
    if (const char* e = std::getenv("S2C_ASSETS")) candidates.push_back(e);
    candidates.push_back(std::string(S2C_SOURCE_DIR) + "/assets");
    candidates.push_back(std::string(S2C_INSTALL_DATADIR) + "/assets");
    candidates.push_back("/usr/share/s2c/assets");
    candidates.push_back("assets");
    for (const auto& c : candidates) {
      std::error_code ec;
      if (fs::is_directory(fs::path(c) / "robots", ec)) return fs::absolute(c).string();
    }
    throw InputError("assets: no assets folder found (set S2C_ASSETS to the s2c assets folder)");
  }();
  return dir;
}

std::string asset_path(const std::string& relative) { return assets_dir() + "/" + relative; }

}  // namespace s2c
