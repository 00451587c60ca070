// The console's round state machine as data: one table of legal transitions
// (phase x event -> phase), pure and unit-tested. The console changes its
// phase only through next_phase() and does the I/O that goes with a
// transition (trial store, ROUND_EVENT, round log) after the phase has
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

namespace s2c::console {

enum class Phase { idle, armed, countdown, running, finished, estop };
enum class Event { arm, start, go, finish, hold_over, abort, estop, reset_estop };

// The phase after `e` in `from`, or nullopt when `e` is not legal there.
std::optional<Phase> next_phase(Phase from, Event e);

// armed, countdown or running: a round exists and the robot is under control.
bool is_live(Phase p);

const char* phase_name(Phase p);  // "idle" ... "estop" (console_status_t.state)
const char* event_name(Event e);  // "arm" ... "reset_estop"
int8_t phase_code(Phase p);       // trial_state_t::PHASE_*

}  // namespace s2c::console
