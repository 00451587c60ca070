// Live progress for long jobs: step / total, rate, ETA and named metrics.
//
// On a terminal the line is redrawn in place (at most 5 times a second); when
// stderr is not a terminal a plain line is printed every `plain_interval_s`,
// and the last line once: finish() prints nothing new when update() already
// printed the final step with the same metrics.
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace s2c {

class Progress {
 public:
  Progress(std::string label, long total, std::string unit = "it", double plain_interval_s = 10.0);
  ~Progress();
  // `rate_count`: the count the rate is measured in (e.g. env steps), may
  // differ from `done` (iterations).
  void update(long done, const std::vector<std::pair<std::string, std::string>>& metrics = {},
              double rate_count = -1, const std::string& rate_unit = "");
  void finish(const std::string& summary = "");
  // Formats a number compactly for metric fields.
  static std::string num(double x, int precision = 3);
  static std::string duration(double seconds);
  // Can be turned off globally (tests, --quiet).
  static void set_quiet(bool q);
  // Plain lines even on a terminal (no redraw in place), for the Progress
  // objects made while it is on: several jobs report at once.
  static void set_plain(bool p);

 private:
  void print(bool final_line);
  std::string label_, unit_, rate_unit_;
  long total_, done_ = 0;
  double rate_count_ = -1;
  std::vector<std::pair<std::string, std::string>> metrics_;
  double plain_interval_s_;
  bool tty_, finished_ = false;
  // What the last plain (non-terminal) line showed, so finish() does not repeat it.
  long printed_done_ = -1;
  std::vector<std::pair<std::string, std::string>> printed_metrics_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace s2c
