#include "backend/base/paths.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

#include "backend/base/error.h"

namespace s2c {

namespace {

namespace fs = std::filesystem;

// The source tree of the build tree the running binary lives in: the build
// tree's top folder holds `s2c-source-dir` (written by CMake at configure
// time) naming it. Nothing about the source tree is compiled into the
// library, so an installed copy names no build machine's folders.
std::optional<std::string> build_tree_source_dir() {
  std::error_code ec;
  fs::path dir = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return std::nullopt;
  for (dir = dir.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    std::ifstream in(dir / "s2c-source-dir");
    std::string line;
    if (in && std::getline(in, line) && !line.empty()) return line;
    if (dir == dir.root_path()) break;
  }
  return std::nullopt;
}

}  // namespace

const std::string& assets_dir() {
  static const std::string dir = [] {
    std::vector<std::string> candidates;
    if (const char* e = std::getenv("S2C_ASSETS")) candidates.push_back(e);
    if (auto src = build_tree_source_dir()) candidates.push_back(*src + "/assets");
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
