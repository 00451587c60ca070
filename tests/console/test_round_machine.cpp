// The round state machine as data (backend/console/round_machine.h): the
// phase x event table, and every phase x operator command pair of the command
// table against an expectation written out here, independently of the code.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "backend/comm/messages.h"
#include "backend/console/round_machine.h"

using namespace s2c::console;
using s2c_lcm::operator_cmd_t;

namespace {

const Phase kPhases[] = {Phase::idle, Phase::armed, Phase::countdown, Phase::running, Phase::finished, Phase::estop};
const char* const kPhaseNames[] = {"idle", "armed", "countdown", "running", "finished", "estop"};

struct CommandExpectation {
  Command command;
  int8_t code;       // operator_cmd_t
  const char* name;  // in refusals, "ARM in state estop"
  // Per phase (idle armed countdown running finished estop): "-" refused,
  // "=" legal and the phase stays, else the phase it leads to.
  const char* after[6];
};

const CommandExpectation kCommands[] = {
    {Command::arm, operator_cmd_t::ARM, "ARM", {"armed", "armed", "-", "-", "armed", "-"}},
    {Command::start, operator_cmd_t::START, "START", {"-", "countdown", "-", "-", "-", "-"}},
    {Command::abort, operator_cmd_t::ABORT, "ABORT", {"-", "idle", "idle", "idle", "-", "-"}},
    {Command::estop, operator_cmd_t::ESTOP, "ESTOP", {"estop", "estop", "estop", "estop", "estop", "estop"}},
    {Command::annotate, operator_cmd_t::ANNOTATE, "ANNOTATE", {"=", "=", "=", "=", "=", "="}},
    {Command::export_, operator_cmd_t::EXPORT, "EXPORT", {"=", "=", "=", "=", "=", "="}},
    {Command::reset_estop, operator_cmd_t::RESET_ESTOP, "RESET_ESTOP", {"-", "-", "-", "-", "-", "idle"}},
    {Command::human_input, operator_cmd_t::HUMAN_INPUT, "HUMAN_INPUT", {"=", "=", "=", "=", "=", "="}},
    {Command::job, operator_cmd_t::JOB, "JOB", {"=", "=", "=", "=", "=", "="}},
};

bool live_phase(Phase p) { return p == Phase::armed || p == Phase::countdown || p == Phase::running; }

// The actions a legal command takes in phase p, as docs/CONSOLE.md states them.
unsigned expected_actions(Command c, Phase p) {
  switch (c) {
    case Command::arm:
      return kStoreRound | kOpenLog | kPublishEvent | kAnswerLater | (p == Phase::armed ? kAbortLive : 0u);
    case Command::start: return 0;
    case Command::abort: return kAbortLive;
    case Command::estop: return kStopRobot | kPublishEvent | (live_phase(p) ? kAbortLive : 0u);
    case Command::reset_estop: return kDampRobot;
    case Command::annotate:
    case Command::export_: return kPublishEvent | kAnswerLater;
    case Command::human_input:
    case Command::job: return 0;
  }
  return ~0u;
}

}  // namespace

// ---------------------------------------------------------------- phase x event

TEST(ConsoleRoundMachine, TheTableIsTheDocumentedMachine) {
  using P = Phase;
  using E = Event;
  EXPECT_EQ(next_phase(P::idle, E::arm), P::armed);
  EXPECT_EQ(next_phase(P::finished, E::arm), P::armed);
  EXPECT_EQ(next_phase(P::armed, E::arm), P::armed);
  EXPECT_EQ(next_phase(P::armed, E::start), P::countdown);
  EXPECT_EQ(next_phase(P::countdown, E::go), P::running);
  EXPECT_EQ(next_phase(P::running, E::finish), P::finished);
  EXPECT_EQ(next_phase(P::finished, E::hold_over), P::idle);
  for (P p : {P::armed, P::countdown, P::running}) EXPECT_EQ(next_phase(p, E::abort), P::idle);
  EXPECT_FALSE(next_phase(P::idle, E::start));
  EXPECT_FALSE(next_phase(P::running, E::arm));
  EXPECT_FALSE(next_phase(P::countdown, E::start));
  EXPECT_FALSE(next_phase(P::idle, E::abort));
  EXPECT_FALSE(next_phase(P::finished, E::abort));
  EXPECT_FALSE(next_phase(P::idle, E::reset_estop));
}

TEST(ConsoleRoundMachine, EstopFromEveryPhaseAndOnlyResetLeavesIt) {
  const Event events[] = {Event::arm,   Event::start, Event::go,    Event::finish,
                          Event::hold_over, Event::abort, Event::estop, Event::reset_estop};
  for (Phase p : kPhases) EXPECT_EQ(next_phase(p, Event::estop), Phase::estop) << phase_name(p);
  for (Event e : events) {
    auto to = next_phase(Phase::estop, e);
    if (e == Event::reset_estop) EXPECT_EQ(to, Phase::idle);
    else if (e == Event::estop) EXPECT_EQ(to, Phase::estop);
    else EXPECT_FALSE(to) << event_name(e) << " must not leave estop";
  }
  // is_live is exactly the phases with a round under control.
  for (Phase p : kPhases) EXPECT_EQ(is_live(p), live_phase(p)) << phase_name(p);
}

TEST(ConsoleRoundMachine, EachPhaseSendsItsRobotCommand) {
  EXPECT_EQ(robot_command(Phase::estop), RobotCommand::stop);
  EXPECT_EQ(robot_command(Phase::armed), RobotCommand::stand);
  EXPECT_EQ(robot_command(Phase::countdown), RobotCommand::stand);
  EXPECT_EQ(robot_command(Phase::running), RobotCommand::policy);
  EXPECT_EQ(robot_command(Phase::idle), RobotCommand::hold);
  EXPECT_EQ(robot_command(Phase::finished), RobotCommand::hold);
  for (int i = 0; i < 6; ++i) EXPECT_STREQ(phase_name(kPhases[i]), kPhaseNames[i]);
}

// ---------------------------------------------------------------- phase x command

TEST(ConsoleRoundMachine, EveryPhaseAndCommandPairIsTheDocumentedOne) {
  int pairs = 0;
  for (const auto& x : kCommands) {
    for (int i = 0; i < 6; ++i) {
      const Phase p = kPhases[i];
      const std::string after = x.after[i];
      const std::string where = std::string(x.name) + " in " + kPhaseNames[i];
      const CommandRule r = command_rule(p, x.command);
      ++pairs;
      if (after == "-") {
        EXPECT_FALSE(r.legal) << where;
        EXPECT_FALSE(r.to) << where;
        EXPECT_EQ(r.actions, 0u) << where;
        EXPECT_EQ(refusal(p, x.command), std::string(x.name) + " in state " + kPhaseNames[i]) << where;
        continue;
      }
      EXPECT_TRUE(r.legal) << where;
      EXPECT_EQ(refusal(p, x.command), "") << where;
      EXPECT_EQ(r.actions, expected_actions(x.command, p)) << where;
      if (after == "=") {
        EXPECT_FALSE(r.to) << where << " must not change the phase";
        EXPECT_FALSE(r.event) << where;
      } else {
        ASSERT_TRUE(r.to) << where;
        EXPECT_EQ(phase_name(*r.to), after) << where;
        // The command's event leads there in the phase x event table too.
        ASSERT_TRUE(r.event) << where;
        EXPECT_EQ(next_phase(p, *r.event), r.to) << where;
      }
    }
  }
  EXPECT_EQ(pairs, 9 * 6);
}

TEST(ConsoleRoundMachine, RefusalsKeepTheirWording) {
  // What tests, `s2c ctl` users and the UI match on.
  EXPECT_EQ(refusal(Phase::estop, Command::arm), "ARM in state estop");
  EXPECT_EQ(refusal(Phase::running, Command::arm), "ARM in state running");
  EXPECT_EQ(refusal(Phase::idle, Command::start), "START in state idle");
  EXPECT_EQ(refusal(Phase::finished, Command::abort), "ABORT in state finished");
  EXPECT_EQ(refusal(Phase::idle, Command::reset_estop), "RESET_ESTOP in state idle");
  // The e-stop is never refused, and acts first in every phase.
  for (Phase p : kPhases) {
    EXPECT_EQ(refusal(p, Command::estop), "") << phase_name(p);
    EXPECT_TRUE(command_rule(p, Command::estop).acts(kStopRobot)) << phase_name(p);
  }
}

TEST(ConsoleRoundMachine, CommandCodesAreTheMessagesOwn) {
  for (const auto& x : kCommands) {
    EXPECT_EQ(command_of(x.code), x.command) << x.name;
    EXPECT_EQ(command_code(x.command), x.code) << x.name;
    EXPECT_STREQ(command_name(x.command), x.name);
  }
  EXPECT_FALSE(command_of(-1));
  EXPECT_FALSE(command_of(int8_t(operator_cmd_t::JOB + 1)));
  EXPECT_FALSE(command_of(127));
}

TEST(ConsoleRoundMachine, TheDocShowsTheTableTheCodeHas) {
  const std::string table = command_table();
  EXPECT_NE(table.find("| `ARM` | → armed | → armed | refused | refused | → armed | refused | abort the live round "
                       "(in armed), the store creates the round first"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| `RESET_ESTOP` | refused | refused | refused | refused | refused | → idle |"),
            std::string::npos)
      << table;
  std::ifstream f(S2C_CONSOLE_DOC);
  ASSERT_TRUE(f) << S2C_CONSOLE_DOC;
  std::stringstream doc;
  doc << f.rdbuf();
  EXPECT_NE(doc.str().find(table), std::string::npos)
      << "docs/CONSOLE.md (the round state machine) must show the command table as the code has it:\n"
      << table;
}
