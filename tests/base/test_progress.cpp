// Progress off a terminal (stderr redirected to a file): every line printed
// once. Regression: finish() used to repeat the line update() had just printed
// for the last step, so each progress bar's last line appeared twice in logs.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "backend/base/fileio.h"
#include "backend/base/progress.h"

namespace {

// Runs f with stderr sent to a temporary file; returns what it wrote.
std::string capture_stderr(const std::function<void()>& f) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("s2c_progress_" + std::to_string(::getpid()) + ".txt")).string();
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO);
  FILE* file = std::fopen(path.c_str(), "w");
  EXPECT_NE(file, nullptr);
  ::dup2(::fileno(file), STDERR_FILENO);
  f();
  std::fflush(stderr);
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  std::fclose(file);
  std::string text = s2c::read_file(path);
  std::filesystem::remove(path);
  return text;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST(Progress, LastLineOffTerminalPrintedOnce) {
  const std::string out = capture_stderr([] {
    s2c::Progress p("job", 3, "it", 1000.0);  // no interval line within the test
    for (long i = 1; i <= 3; ++i) p.update(i, {{"loss", "0.5"}});
    p.finish();
  });
  EXPECT_EQ(count(out, "job 3/3 it"), 1) << out;
  EXPECT_EQ(count(out, "\n"), 1) << out;
  EXPECT_EQ(count(out, "\r"), 0) << "no terminal redraw off a terminal: " << out;
}

TEST(Progress, FinishPrintsWhatIsNew) {
  // A summary, or metrics that changed after the last printed step, are new:
  // finish() prints the final line with them.
  const std::string out = capture_stderr([] {
    s2c::Progress p("job", 2, "it", 1000.0);
    p.update(2, {{"loss", "0.5"}});
    p.finish("best 7");
  });
  EXPECT_EQ(count(out, "job 2/2 it"), 2) << out;
  EXPECT_EQ(count(out, "best 7"), 1) << out;
  // Finishing before the last step prints the final state once.
  const std::string early = capture_stderr([] {
    s2c::Progress p("early", 5, "it", 1000.0);
    p.update(2);
    p.finish();
  });
  EXPECT_EQ(count(early, "early 2/5 it"), 1) << early;
}
