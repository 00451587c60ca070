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

// Puts the folder `staged` (complete, on the same filesystem) at `path`,
// replacing whatever is there, so that a crash at any instant leaves `path`
// naming either the old folder or the new one, never nothing:
//   path absent:  rename(staged, path);
//   path present: renameat2(staged, path, RENAME_EXCHANGE) swaps the two at
//                 once, then the old folder (now at `staged`) is removed.
// Where the filesystem refuses the exchange (EINVAL, ENOSYS, EOPNOTSUPP) it
// falls back to rename(path, path.old.PID) then rename(staged, path), which
// is not crash-atomic: a crash between them leaves the old folder at
// path.old.PID. Returns true when the atomic path was taken.
// std::runtime_error naming the path on failure (`staged` is left as it is).
// `step` (tests only) is called between the steps with "exchanged",
// "renamed-old" or "renamed" so that a test can stop there like a crash.
bool replace_dir_atomic(const std::string& staged, const std::string& path,
                        void (*step)(const char* what) = nullptr);

// mkdir -p; throws std::runtime_error on failure.
void make_dirs(const std::string& path);

}  // namespace s2c
