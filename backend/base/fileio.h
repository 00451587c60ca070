// Files: read whole, write atomically (temporary name, fsync, rename), make folders.
#pragma once

#include <string>
#include <string_view>

namespace s2c {

// Writes `data` to `path` so that readers see either the old file or the whole
// new one, never a half-written file: write PATH.tmp.PID, fsync, rename.
void write_file_atomic(const std::string& path, std::string_view data);

// Reads a whole file; throws InputError naming the path when it cannot.
std::string read_file(const std::string& path);

bool file_exists(const std::string& path);

// mkdir -p; throws std::runtime_error on failure.
void make_dirs(const std::string& path);

}  // namespace s2c
