// Background training jobs the operator starts from the console (OPERATOR_CMD
// JOB): `s2c synthesize` (stage 1) or `s2c train` (stage 2) run as child
// processes of the same binary,
//   EXE KIND --config CONFIG --out JOBS_DIR/KIND_<utc>_<id>
// with their output in that folder's job.log. Their plain progress lines
// ("label done/total unit | ...", backend/base/progress.h) are parsed into
// job_status_t for CONSOLE_STATUS. Children get SIGTERM when the console
// exits (and when it dies: PR_SET_PDEATHSIG), so no training outlives it
// unnoticed.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "backend/comm/messages.h"

namespace s2c::console {

// Fraction done of a progress line ("... 12/400 it | ..."): the first
// "N/M" with M > 0; -1 when the line has none.
double parse_progress(const std::string& line);

class JobRunner {
 public:
  static constexpr size_t kKeepEnded = 8;  // ended jobs kept in status() (the newest)

  JobRunner(std::string exe, std::string jobs_dir, int max_jobs);
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Starts a job and returns its id. InputError for an unknown kind
  // (synthesize | train), a config file that does not exist, or too many
  // running jobs; std::runtime_error when the process cannot be started.
  int start(const std::string& kind, const std::string& config_path);
  // Reaps children that exited and forgets all but the newest kKeepEnded
  // ended jobs (their folders stay) (call from the loop, cheaply, any rate).
  void poll();
  std::vector<s2c_lcm::job_status_t> status() const;
  int running() const;
  // The job's folder ("" for an unknown id).
  std::string dir(int id) const;

 private:
  struct Job {
    int id = 0;
    std::string kind, dir;
    pid_t pid = -1;
    int fd = -1;
    std::string state = "running";  // running | finished | failed
    std::string line;
    double progress = 0;
    int exit_code = 0;
    std::thread reader;
  };
  void read_output(Job* j);

  std::string exe_, dir_;
  int max_jobs_;
  mutable std::mutex mu_;
  std::vector<std::unique_ptr<Job>> jobs_;
  int next_id_ = 1;
};

}  // namespace s2c::console
