// Error types shared by every part of s2c.
//
// InputError: the user gave us something wrong (a file, a key, a value). The
// message is one line naming the file, the field and the bad value; `s2c`
// exits with code 2. Anything else that escapes a command is a runtime failure
// (exit code 1).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace s2c {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

// Builds "where: field = 'value': what" messages in one expression.
inline std::string bad_value(const std::string& where, const std::string& field,
                             const std::string& value, const std::string& expected) {
  std::ostringstream s;
  s << where << ": " << field << " = '" << value << "': " << expected;
  return s.str();
}

[[noreturn]] inline void throw_input(const std::string& where, const std::string& field,
                                     const std::string& value, const std::string& expected) {
  throw InputError(bad_value(where, field, value, expected));
}

}  // namespace s2c
