#include "backend/base/progress.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace s2c {

static std::atomic<bool> g_quiet{false}, g_plain{false};

void Progress::set_quiet(bool q) { g_quiet = q; }
void Progress::set_plain(bool p) { g_plain = p; }

Progress::Progress(std::string label, long total, std::string unit, double plain_interval_s)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      plain_interval_s_(plain_interval_s),
      tty_(!g_plain && ::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() {
  if (!finished_ && tty_ && done_ > 0 && !g_quiet) std::fputc('\n', stderr);
}

std::string Progress::num(double x, int precision) {
  if (!std::isfinite(x)) return "nan";
  char buf[64];
  double a = std::fabs(x);
  if (a != 0 && (a >= 1e6 || a < 1e-3))
    std::snprintf(buf, sizeof buf, "%.*g", precision, x);
  else
    std::snprintf(buf, sizeof buf, "%.*g", precision + (a >= 1000 ? 2 : a >= 100 ? 1 : 0), x);
  return buf;
}

std::string Progress::duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

void Progress::update(long done, const std::vector<std::pair<std::string, std::string>>& metrics,
                      double rate_count, const std::string& rate_unit) {
  done_ = done;
  metrics_ = metrics;
  if (rate_count >= 0) {
    rate_count_ = rate_count;
    rate_unit_ = rate_unit;
  }
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - last_print_).count();
  bool due = tty_ ? since >= 0.2 : since >= plain_interval_s_;
  if (due || done_ >= total_) print(false);
}

void Progress::finish(const std::string& summary) {
  if (finished_) return;
  finished_ = true;
  if (!summary.empty()) metrics_.push_back({"", summary});
  // Off a terminal each line stays: repeating the line update() just printed
  // for the last step would show it twice.
  if (!tty_ && printed_done_ == done_ && printed_metrics_ == metrics_) return;
  print(true);
}

void Progress::print(bool final_line) {
  if (g_quiet) return;
  auto now = std::chrono::steady_clock::now();
  last_print_ = now;
  double el = std::chrono::duration<double>(now - start_).count();
  std::ostringstream s;
  s << label_ << " " << done_ << "/" << total_ << " " << unit_;
  if (el > 0 && done_ > 0) {
    double rate = (rate_count_ >= 0 ? rate_count_ : double(done_)) / el;
    s << " | " << num(rate) << " " << (rate_count_ >= 0 ? rate_unit_ : unit_) << "/s";
    if (done_ < total_) s << " | ETA " << duration(el * double(total_ - done_) / double(done_));
    else s << " | " << duration(el);
  }
  for (auto& [k, v] : metrics_) s << " | " << (k.empty() ? "" : k + " ") << v;
  std::string line = s.str();
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
    printed_done_ = done_;
    printed_metrics_ = metrics_;
  }
  std::fflush(stderr);
}

}  // namespace s2c
