#include "backend/console/jobs.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "backend/base/error.h"
#include "backend/base/text.h"
#include "backend/base/fileio.h"

namespace s2c::console {
namespace fs = std::filesystem;

double parse_progress(const std::string& line) {
  for (size_t i = 0; i < line.size(); ++i) {
    if (line[i] != '/' || i == 0) continue;
    size_t a = i;
    while (a > 0 && std::isdigit(static_cast<unsigned char>(line[a - 1]))) --a;
    size_t b = i + 1;
    while (b < line.size() && std::isdigit(static_cast<unsigned char>(line[b]))) ++b;
    if (a == i || b == i + 1 || b - (i + 1) > 15 || i - a > 15) continue;
    double done = std::stod(line.substr(a, i - a)), total = std::stod(line.substr(i + 1, b - i - 1));
    if (total > 0) return std::min(1.0, done / total);
  }
  return -1;
}

JobRunner::JobRunner(std::string exe, std::string jobs_dir, int max_jobs)
    : exe_(std::move(exe)), dir_(std::move(jobs_dir)), max_jobs_(max_jobs) {}

JobRunner::~JobRunner() {
  std::vector<pid_t> live;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& j : jobs_)
      if (j->pid > 0 && j->state == "running") live.push_back(j->pid);
  }
  for (pid_t p : live) ::kill(p, SIGTERM);
  for (pid_t p : live) {
    int st = 0;
    for (int i = 0; i < 50; ++i) {  // up to 5 s for a clean exit, then SIGKILL
      if (::waitpid(p, &st, WNOHANG) == p) break;
      if (i == 49) {
        ::kill(p, SIGKILL);
        ::waitpid(p, &st, 0);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  for (auto& j : jobs_)
    if (j->reader.joinable()) j->reader.join();
}

int JobRunner::running() const {
  std::lock_guard<std::mutex> lock(mu_);
  int n = 0;
  for (const auto& j : jobs_) n += j->state == "running";
  return n;
}

std::string JobRunner::dir(int id) const {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& j : jobs_)
    if (j->id == id) return j->dir;
  return "";
}

int JobRunner::start(const std::string& kind, const std::string& config_path) {
  if (kind != "synthesize" && kind != "train")
    throw_input("JOB", "method", kind, "expected 'synthesize' or 'train'");
  if (config_path.empty() || !fs::is_regular_file(config_path))
    throw_input("JOB", "text", config_path, "expected the path of an existing config file");
  if (running() >= max_jobs_)
    throw_input("JOB", "jobs", std::to_string(running()),
                "at most " + std::to_string(max_jobs_) + " jobs run at once (console.max_jobs)");
  auto j = std::make_unique<Job>();
  {
    std::lock_guard<std::mutex> lock(mu_);
    j->id = next_id_++;
  }
  j->kind = kind;
  char stamp[32];
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  j->dir = (fs::path(dir_) / (kind + "_" + stamp + "_" + std::to_string(j->id))).string();
  make_dirs(j->dir);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("job: pipe: ") + std::strerror(errno));
  std::vector<std::string> args = {exe_, kind, "--config", config_path, "--out", j->dir};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(std::string("job: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {  // child: only async-signal-safe calls until exec
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  j->pid = pid;
  j->fd = fds[0];
  j->line = "started: " + kind + " --config " + config_path;
  Job* raw = j.get();
  {
    std::lock_guard<std::mutex> lock(mu_);
    jobs_.push_back(std::move(j));
  }
  raw->reader = std::thread([this, raw] { read_output(raw); });
  return raw->id;
}

void JobRunner::read_output(Job* j) {
  FILE* log = std::fopen((j->dir + "/job.log").c_str(), "w");
  std::string pending;
  char buf[4096];
  for (;;) {
    ssize_t n = ::read(j->fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    if (log) {
      std::fwrite(buf, 1, size_t(n), log);
      std::fflush(log);
    }
    pending.append(buf, size_t(n));
    size_t pos;
    while ((pos = pending.find_first_of("\r\n")) != std::string::npos) {
      std::string line = pending.substr(0, pos);
      pending.erase(0, pos + 1);
      if (line.empty()) continue;
      line = printable(line, 200);  // a child's bytes: one safe line for CONSOLE_STATUS
      double p = parse_progress(line);
      std::lock_guard<std::mutex> lock(mu_);
      j->line = line;
      if (p >= 0) j->progress = p;
    }
  }
  ::close(j->fd);
  if (log) std::fclose(log);
}

void JobRunner::poll() {
  std::vector<std::unique_ptr<Job>> done;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& j : jobs_) {
      if (j->state != "running" || j->pid <= 0) continue;
      int st = 0;
      pid_t r = ::waitpid(j->pid, &st, WNOHANG);
      if (r != j->pid) continue;
      j->exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      j->state = j->exit_code == 0 ? "finished" : "failed";
      if (j->exit_code == 0) j->progress = 1.0;
      j->pid = -1;
    }
    // Bounded list: every running job and the newest kKeepEnded that ended.
    size_t ended = 0;
    for (auto it = jobs_.rbegin(); it != jobs_.rend(); ++it)
      if ((*it)->state != "running" && ++ended > kKeepEnded) (*it)->pid = -2;  // mark
    for (auto it = jobs_.begin(); it != jobs_.end();) {
      if ((*it)->pid == -2) {
        done.push_back(std::move(*it));
        it = jobs_.erase(it);
      } else {
        ++it;
      }
    }
  }
  // Their output readers end at EOF (the child has exited): join outside the lock.
  for (auto& j : done)
    if (j->reader.joinable()) j->reader.join();
}

std::vector<s2c_lcm::job_status_t> JobRunner::status() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<s2c_lcm::job_status_t> v;
  for (const auto& j : jobs_) {
    s2c_lcm::job_status_t s{};
    s.job_id = j->id;
    s.kind = j->kind;
    s.state = j->state;
    s.progress = float(j->progress);
    s.line = j->state == "failed" ? "exit code " + std::to_string(j->exit_code) + ": " + j->line : j->line;
    v.push_back(s);
  }
  return v;
}

}  // namespace s2c::console
