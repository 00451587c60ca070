#include "backend/base/fileio.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE (glibc >= 2.28)
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "backend/base/error.h"

namespace s2c {

void write_file_atomic(const std::string& path, std::string_view data) {
  namespace fs = std::filesystem;
  fs::path p(path);
  if (p.has_parent_path()) make_dirs(p.parent_path().string());
  std::string tmp = path + ".tmp." + std::to_string(::getpid());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
  size_t done = 0;
  while (done < data.size()) {
    ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(path + ": write failed (" + std::strerror(e) + ")");
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": fsync/close failed (" + std::strerror(e) + ")");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": rename failed (" + std::strerror(e) + ")");
  }
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open file (does it exist?)");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

bool file_exists(const std::string& path) { return std::filesystem::exists(path); }

bool replace_dir_atomic(const std::string& staged, const std::string& path, void (*step)(const char*)) {
  namespace fs = std::filesystem;
  auto fail = [&](const char* what, int e) {
    throw std::runtime_error(path + ": cannot " + what + " (" + std::strerror(e) + ")");
  };
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(path, ec))) {
    if (::rename(staged.c_str(), path.c_str()) != 0) fail("move the new folder in", errno);
    if (step) step("renamed");
    return true;
  }
  if (::renameat2(AT_FDCWD, staged.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) == 0) {
    if (step) step("exchanged");
    fs::remove_all(staged, ec);  // the old folder; a leftover is harmless
    return true;
  }
  const int e = errno;
  if (e != EINVAL && e != ENOSYS && e != EOPNOTSUPP) fail("swap in the new folder", e);
  const std::string old = path + ".old." + std::to_string(::getpid());
  fs::remove_all(old, ec);
  if (::rename(path.c_str(), old.c_str()) != 0) fail("move the old folder aside", errno);
  if (step) step("renamed-old");
  if (::rename(staged.c_str(), path.c_str()) != 0) {
    const int e2 = errno;
    ::rename(old.c_str(), path.c_str());  // put the old one back
    fail("move the new folder in", e2);
  }
  if (step) step("renamed");
  fs::remove_all(old, ec);
  return false;
}

void make_dirs(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot create folder (" + ec.message() + ")");
}

}  // namespace s2c
