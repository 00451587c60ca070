// Text that comes from peers (LCM strings, file contents): validation, safe
// printing and a rate limit for the lines it causes.
//
//   if (!valid_text(cmd.sender)) reject;            // NUL bytes or bad UTF-8
//   std::fprintf(stderr, "... '%s'\n", printable(cmd.sender).c_str());
//   LineThrottle t(10, 1'000'000);                   // 10 lines a second
//   if (t.allow(now_us)) print(...);                 // t.suppressed() counts the rest
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace s2c {

// True when `s` is well-formed UTF-8 (no overlong forms, no surrogates,
// nothing above U+10FFFF) and holds no NUL byte.
bool valid_text(std::string_view s);

// A one-line, terminal-safe rendering of untrusted text: printable ASCII as
// is, control bytes (ESC, CR, LF, DEL, ...) and every byte of invalid UTF-8
// as \xHH, valid non-ASCII UTF-8 kept; cut to at most `max_bytes` of input
// with "...(N bytes)" appended when longer.
std::string printable(std::string_view s, size_t max_bytes = 80);

// At most `lines` events per `period_us`; the rest are counted.
class LineThrottle {
 public:
  LineThrottle(int lines, int64_t period_us) : lines_(lines), period_us_(period_us) {}
  // True when a line may be printed at `now_us` (any monotonic clock).
  bool allow(int64_t now_us);
  // Events refused since the last allowed one after a new period began
  // (print it with the next allowed line: "(N more suppressed)").
  int64_t take_suppressed();
  int64_t suppressed_total() const { return total_suppressed_; }

 private:
  int lines_;
  int64_t period_us_;
  int64_t window_start_ = INT64_MIN;
  int used_ = 0;
  int64_t suppressed_ = 0, total_suppressed_ = 0;
};

}  // namespace s2c
