#include "backend/console/round_machine.h"

#include <iterator>
#include <utility>

#include "backend/comm/messages.h"

namespace s2c::console {

namespace {

struct Transition {
  Phase from;
  Event event;
  Phase to;
};

// Every legal transition; anything not listed is refused. E-stop rows are
// generated below for every phase.
constexpr Transition kTable[] = {
    {Phase::idle, Event::arm, Phase::armed},
    {Phase::finished, Event::arm, Phase::armed},
    {Phase::armed, Event::arm, Phase::armed},
    {Phase::armed, Event::start, Phase::countdown},
    {Phase::countdown, Event::go, Phase::running},
    {Phase::running, Event::finish, Phase::finished},
    {Phase::finished, Event::hold_over, Phase::idle},
    {Phase::armed, Event::abort, Phase::idle},
    {Phase::countdown, Event::abort, Phase::idle},
    {Phase::running, Event::abort, Phase::idle},
    {Phase::estop, Event::reset_estop, Phase::idle},
};

// Sets of phases, for the command table.
constexpr unsigned bit(Phase p) { return 1u << unsigned(p); }
constexpr unsigned kLive = bit(Phase::armed) | bit(Phase::countdown) | bit(Phase::running);
constexpr unsigned kAnyPhase = kLive | bit(Phase::idle) | bit(Phase::finished) | bit(Phase::estop);

struct CommandRow {
  Command command;
  unsigned phases;  // where it is legal (with these actions)
  std::optional<Event> event;
  unsigned actions;
};

// Every legal (command, phase); anything not listed is refused. A command
// with an event goes where next_phase takes that event.
constexpr CommandRow kCommands[] = {
    {Command::arm, bit(Phase::idle) | bit(Phase::finished), Event::arm,
     kStoreRound | kOpenLog | kPublishEvent | kAnswerLater},
    {Command::arm, bit(Phase::armed), Event::arm, kAbortLive | kStoreRound | kOpenLog | kPublishEvent | kAnswerLater},
    {Command::start, bit(Phase::armed), Event::start, 0},
    {Command::abort, kLive, Event::abort, kAbortLive},
    {Command::estop, kAnyPhase & ~kLive, Event::estop, kStopRobot | kPublishEvent},
    {Command::estop, kLive, Event::estop, kStopRobot | kAbortLive | kPublishEvent},
    {Command::reset_estop, bit(Phase::estop), Event::reset_estop, kDampRobot},
    {Command::annotate, kAnyPhase, std::nullopt, kPublishEvent | kAnswerLater},
    {Command::export_, kAnyPhase, std::nullopt, kPublishEvent | kAnswerLater},
    {Command::human_input, kAnyPhase, std::nullopt, 0},
    {Command::job, kAnyPhase, std::nullopt, 0},
};

}  // namespace

std::optional<Phase> next_phase(Phase from, Event e) {
  if (e == Event::estop) return Phase::estop;  // from anywhere, always
  for (const auto& t : kTable)
    if (t.from == from && t.event == e) return t.to;
  return std::nullopt;
}

bool is_live(Phase p) { return p == Phase::armed || p == Phase::countdown || p == Phase::running; }

RobotCommand robot_command(Phase p) {
  switch (p) {
    case Phase::estop: return RobotCommand::stop;
    case Phase::armed:
    case Phase::countdown: return RobotCommand::stand;
    case Phase::running: return RobotCommand::policy;
    case Phase::idle:
    case Phase::finished: return RobotCommand::hold;
  }
  return RobotCommand::stop;
}

CommandRule command_rule(Phase p, Command c) {
  for (const auto& row : kCommands) {
    if (row.command != c || !(row.phases & bit(p))) continue;
    CommandRule r;
    r.event = row.event;
    if (row.event) {
      r.to = next_phase(p, *row.event);
      if (!r.to) return {};  // the two tables disagree: refused (a unit test keeps them in step)
    }
    r.legal = true;
    r.actions = row.actions;
    return r;
  }
  return {};
}

std::string refusal(Phase p, Command c) {
  if (command_rule(p, c).legal) return "";
  return std::string(command_name(c)) + " in state " + phase_name(p);
}

std::string command_table() {
  const Phase phases[] = {Phase::idle, Phase::armed, Phase::countdown, Phase::running, Phase::finished, Phase::estop};
  const Command commands[] = {Command::arm,         Command::start,    Command::abort,
                              Command::estop,       Command::annotate, Command::export_,
                              Command::reset_estop, Command::human_input, Command::job};
  const std::pair<Action, const char*> actions[] = {{kStopRobot, "phase and MODE_STOP before anything else"},
                                                    {kAbortLive, "abort the live round"},
                                                    {kStoreRound, "the store creates the round first"},
                                                    {kOpenLog, "open its log"},
                                                    {kDampRobot, "the robot stays damped"},
                                                    {kPublishEvent, "ROUND_EVENT"},
                                                    {kAnswerLater, "answered by the I/O worker"}};
  std::string t = "| command |";
  for (Phase p : phases) t += std::string(" ") + phase_name(p) + " |";
  t += " actions |\n|---|";
  for (size_t i = 0; i < std::size(phases); ++i) t += "---|";
  t += "---|\n";
  for (Command c : commands) {
    t += std::string("| `") + command_name(c) + "` |";
    for (Phase p : phases) {
      const CommandRule r = command_rule(p, c);
      t += !r.legal ? " refused |" : r.to ? std::string(" → ") + phase_name(*r.to) + " |" : " stays |";
    }
    // Each action, with the phases it applies in when not all legal ones.
    std::string acts;
    for (const auto& [a, name] : actions) {
      std::string in;
      bool everywhere = true, anywhere = false;
      for (Phase p : phases) {
        const CommandRule r = command_rule(p, c);
        if (!r.legal) continue;
        if (r.acts(a)) {
          anywhere = true;
          in += std::string(in.empty() ? "" : ", ") + phase_name(p);
        } else {
          everywhere = false;
        }
      }
      if (!anywhere) continue;
      acts += std::string(acts.empty() ? "" : ", ") + name + (everywhere ? "" : " (in " + in + ")");
    }
    t += " " + (acts.empty() ? std::string("—") : acts) + " |\n";
  }
  return t;
}

std::optional<Command> command_of(int8_t code) {
  using s2c_lcm::operator_cmd_t;
  switch (code) {
    case operator_cmd_t::ARM: return Command::arm;
    case operator_cmd_t::START: return Command::start;
    case operator_cmd_t::ABORT: return Command::abort;
    case operator_cmd_t::ESTOP: return Command::estop;
    case operator_cmd_t::ANNOTATE: return Command::annotate;
    case operator_cmd_t::EXPORT: return Command::export_;
    case operator_cmd_t::RESET_ESTOP: return Command::reset_estop;
    case operator_cmd_t::HUMAN_INPUT: return Command::human_input;
    case operator_cmd_t::JOB: return Command::job;
  }
  return std::nullopt;
}

int8_t command_code(Command c) {
  using s2c_lcm::operator_cmd_t;
  switch (c) {
    case Command::arm: return operator_cmd_t::ARM;
    case Command::start: return operator_cmd_t::START;
    case Command::abort: return operator_cmd_t::ABORT;
    case Command::estop: return operator_cmd_t::ESTOP;
    case Command::annotate: return operator_cmd_t::ANNOTATE;
    case Command::export_: return operator_cmd_t::EXPORT;
    case Command::reset_estop: return operator_cmd_t::RESET_ESTOP;
    case Command::human_input: return operator_cmd_t::HUMAN_INPUT;
    case Command::job: return operator_cmd_t::JOB;
  }
  return -1;
}

const char* command_name(Command c) {
  switch (c) {
    case Command::arm: return "ARM";
    case Command::start: return "START";
    case Command::abort: return "ABORT";
    case Command::estop: return "ESTOP";
    case Command::annotate: return "ANNOTATE";
    case Command::export_: return "EXPORT";
    case Command::reset_estop: return "RESET_ESTOP";
    case Command::human_input: return "HUMAN_INPUT";
    case Command::job: return "JOB";
  }
  return "?";
}

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::idle: return "idle";
    case Phase::armed: return "armed";
    case Phase::countdown: return "countdown";
    case Phase::running: return "running";
    case Phase::finished: return "finished";
    case Phase::estop: return "estop";
  }
  return "?";
}

const char* event_name(Event e) {
  switch (e) {
    case Event::arm: return "arm";
    case Event::start: return "start";
    case Event::go: return "go";
    case Event::finish: return "finish";
    case Event::hold_over: return "hold_over";
    case Event::abort: return "abort";
    case Event::estop: return "estop";
    case Event::reset_estop: return "reset_estop";
  }
  return "?";
}

int8_t phase_code(Phase p) {
  using s2c_lcm::trial_state_t;
  switch (p) {
    case Phase::idle: return trial_state_t::PHASE_IDLE;
    case Phase::armed: return trial_state_t::PHASE_ARMED;
    case Phase::countdown: return trial_state_t::PHASE_COUNTDOWN;
    case Phase::running: return trial_state_t::PHASE_RUNNING;
    case Phase::finished: return trial_state_t::PHASE_FINISHED;
    case Phase::estop: return trial_state_t::PHASE_ESTOP;
  }
  return trial_state_t::PHASE_IDLE;
}

}  // namespace s2c::console
