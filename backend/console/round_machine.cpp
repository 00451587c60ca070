#include "backend/console/round_machine.h"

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

}  // namespace

std::optional<Phase> next_phase(Phase from, Event e) {
  if (e == Event::estop) return Phase::estop;  // from anywhere, always
  for (const auto& t : kTable)
    if (t.from == from && t.event == e) return t.to;
  return std::nullopt;
}

bool is_live(Phase p) { return p == Phase::armed || p == Phase::countdown || p == Phase::running; }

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
