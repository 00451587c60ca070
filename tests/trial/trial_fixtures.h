// Helpers for the trial tests: per-test temporary folders and quick rounds.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "backend/trial/store.h"

namespace s2c::trial::testing {

// A fresh folder per test and process (ctest runs tests in parallel).
inline std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = std::filesystem::temp_directory_path() /
           ("s2c_trial_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" +
            info->name());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline int64_t add_session(TrialStore& s, const std::string& game = "asymmetric") {
  SessionInfo si;
  si.started_us = 1'700'000'000'000'000;
  si.robot = "go2";
  si.game = game;
  si.twin = true;
  si.config = "control_hz: 50\n";
  return s.create_session(si);
}

struct Finished {
  std::string method = "s2c";
  std::string role = "attacker";
  std::string winner = "robot";
  std::string cause = "touchdown";
  std::string fault = "";
  bool safe = true;
  std::optional<double> hps = 2.0, hpa = 5.0;
};

// Arms, starts and finishes a round; returns its id.
inline int64_t add_round(TrialStore& s, int64_t session, const Finished& f) {
  NewRound nr;
  nr.session = session;
  nr.method = f.method;
  nr.role = f.role;
  nr.game = "asymmetric";
  nr.armed_us = 1'700'000'000'100'000;
  int64_t id = s.create_round(nr);
  s.set_countdown(id, nr.armed_us + 1'000'000);
  s.start_round(id, nr.armed_us + 4'000'000);
  RoundOutcome o;
  o.finished_us = nr.armed_us + 12'000'000;
  o.winner = f.winner;
  o.cause = f.cause;
  o.fault = f.fault;
  o.robot_safe = f.safe;
  o.duration_s = 8.0;
  o.hps = f.hps;
  o.hpa = f.hpa;
  o.interventions = 3;
  o.log_path = "logs/round_" + std::to_string(id) + ".lcmlog";
  s.finish_round(id, o);
  return id;
}

}  // namespace s2c::trial::testing
