// The console's round state machine as data, pure and unit-tested: one table
// of legal transitions (phase x event -> phase) and one of operator commands
// (phase x command -> legal, the event it makes, the actions that go with
// it). The console changes its phase only through next_phase(), decides a
// command's legality only through command_rule(), and does the I/O that goes
// with a transition (trial store, ROUND_EVENT, round log) after the phase has
// changed, so a failed write never blocks or undoes a state change.
//
//   idle/finished --arm--> armed --start--> countdown --go--> running
//   running --finish--> finished --hold_over--> idle
//   armed --arm--> armed (re-armed: the old round is aborted)
//   armed/countdown/running --abort--> idle   (operator, watchdog, fault)
//   any --estop--> estop --reset_estop--> idle
//
// Nothing but reset_estop leaves estop.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace s2c::console {

enum class Phase { idle, armed, countdown, running, finished, estop };
enum class Event { arm, start, go, finish, hold_over, abort, estop, reset_estop };

// The phase after `e` in `from`, or nullopt when `e` is not legal there.
std::optional<Phase> next_phase(Phase from, Event e);

// armed, countdown or running: a round exists and the robot is under control.
bool is_live(Phase p);

// What ROBOT_CMD carries in a phase: MODE_STOP (estop), a stand-up and then
// the default pose (armed, countdown), the method's command (running), or the
// last targets / damping between rounds (idle, finished).
enum class RobotCommand { stop, stand, policy, hold };
RobotCommand robot_command(Phase p);

// The operator's commands (operator_cmd_t::command).
enum class Command { arm, start, abort, estop, annotate, export_, reset_estop, human_input, job };

// What the console does for a legal command besides the command's own checks
// and I/O (a bitset).
enum Action : unsigned {
  kAbortLive = 1u << 0,     // abort the live round first (ARM: "re-armed", ESTOP: "e-stop", ABORT: the operator's)
  kStopRobot = 1u << 1,     // the phase, then MODE_STOP, before anything that can fail (no session/HMAC/text check)
  kStoreRound = 1u << 2,    // the store creates the round first; the phase changes once it has
  kOpenLog = 1u << 3,       // a round log from the transition on (the previous round's is retired)
  kDampRobot = 1u << 4,     // the robot stays damped until the next ARM stands it up
  kPublishEvent = 1u << 5,  // a ROUND_EVENT (ARMED, ESTOP, ANNOTATED, EXPORTED)
  kAnswerLater = 1u << 6,   // accepted or refused (and counted) when the I/O worker is done
};

struct CommandRule {
  bool legal = false;
  std::optional<Event> event;  // the transition the command makes, if any
  std::optional<Phase> to;     // the phase after it (nullopt: the phase stays)
  unsigned actions = 0;        // Action bits; 0 when not legal
  bool acts(Action a) const { return (actions & a) != 0; }
};

// `c` in phase `p`: whether it is legal there, where it leads (through
// next_phase) and what the console does for it.
CommandRule command_rule(Phase p, Command c);
// Why `c` is refused in `p` ("ARM in state estop"); "" when it is legal.
std::string refusal(Phase p, Command c);

// The command table as docs/CONSOLE.md shows it (Markdown; a unit test keeps
// the doc equal to it).
std::string command_table();

std::optional<Command> command_of(int8_t code);  // operator_cmd_t::ARM ... JOB; nullopt otherwise
int8_t command_code(Command c);
const char* command_name(Command c);  // "ARM" ... "JOB"

const char* phase_name(Phase p);  // "idle" ... "estop" (console_status_t.state)
const char* event_name(Event e);  // "arm" ... "reset_estop"
int8_t phase_code(Phase p);       // trial_state_t::PHASE_*

}  // namespace s2c::console
