#include "ui/ctl.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "backend/base/error.h"
#include "ui/operator.h"
#include "ui/panel.h"

namespace s2c::ui {
namespace {

using RE = s2c_lcm::round_event_t;
using Clock = std::chrono::steady_clock;

const char* const kCommands[] = {"arm", "start", "abort", "estop", "reset-estop", "annotate",
                                 "export", nullptr};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + (v[i].empty() ? "\"\"" : v[i]);
  return s;
}

bool contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

int expected_event(const std::string& c) {
  if (c == "arm") return RE::ARMED;
  if (c == "start") return RE::STARTED;
  if (c == "abort") return RE::ABORTED;
  if (c == "estop") return RE::ESTOP;
  if (c == "annotate") return RE::ANNOTATED;
  if (c == "export") return RE::EXPORTED;
  return -1;  // reset-estop: answered by the status only
}

std::string describe(const RE& e) {
  static const char* names[] = {"ARMED", "STARTED", "FINISHED", "ABORTED", "ANNOTATED", "ESTOP",
                                "EXPORTED"};
  std::string s = (e.kind >= 0 && e.kind <= 6) ? names[e.kind] : "EVENT";
  s += " round " + std::to_string(e.round_id);
  if (!e.method.empty()) s += ", method " + e.method;
  if (!e.robot_role.empty()) s += ", robot " + e.robot_role;
  if (!e.winner.empty()) s += ", winner " + e.winner;
  if (!e.cause.empty()) s += ", cause " + e.cause;
  if (!e.reason.empty()) s += ": " + e.reason;
  return s;
}

}  // namespace

const char* const* ctl_commands() { return kCommands; }

int run_ctl(comm::Bus& bus, const CtlRequest& req, std::ostream& out) {
  bool known = false;
  for (const char* const* c = kCommands; *c; ++c) known |= req.command == *c;
  if (!known)
    throw_input("s2c ctl", "command", req.command,
                "expected arm, start, abort, estop, reset-estop, annotate or export");
  if (!(req.timeout_s > 0)) throw_input("s2c ctl", "--timeout", std::to_string(req.timeout_s), "expected > 0");

  std::optional<s2c_lcm::console_status_t> status;
  std::vector<RE> events;
  bool sent = false;
  int statuses_after = 0;
  auto s_id = bus.subscribe<s2c_lcm::console_status_t>(
      comm::channel::kConsoleStatus,
      [&](const s2c_lcm::console_status_t& m, const comm::MessageInfo&) {
        if (sent && status && m.session_id == status->session_id) ++statuses_after;
        if (!sent || !status || m.session_id == status->session_id) status = m;
      });
  auto e_id = bus.subscribe<RE>(comm::channel::kRoundEvent, [&](const RE& m, const comm::MessageInfo&) {
    if (sent) events.push_back(m);
  });
  struct Unsub {
    comm::Bus& b;
    comm::Bus::SubscriptionId a, c;
    ~Unsub() {
      b.unsubscribe(a);
      b.unsubscribe(c);
    }
  } unsub{bus, s_id, e_id};

  const auto timeout = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(req.timeout_s));
  auto pump_until = [&](Clock::time_point deadline, auto done) {
    while (!done()) {
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return done();
      bus.handle(int(std::min<long long>(left, 50)));
    }
    return true;
  };

  if (req.command == "estop") {
    bus.drain();  // use the session if a status is already waiting; never wait for one
  } else if (!pump_until(Clock::now() + timeout, [&] { return status.has_value(); })) {
    out << "s2c ctl: no CONSOLE_STATUS on " << bus.url() << " within " << req.timeout_s
        << " s (is the console running?)\n";
    return 1;
  }

  OperatorClient op(bus, req.sender.empty() ? default_sender("ctl") : req.sender, req.key);
  if (status) op.set_session(status->session_id);

  if (status && req.command != "estop") {
    const auto& s = *status;
    if (s.hmac_required && !req.key)
      throw InputError("--key: the console (session " + std::to_string(s.session_id) +
                       ") requires HMAC-signed commands; pass its key file with --key FILE");
    if (req.command == "arm") {
      auto roles = roles_for(s.game);
      if (!contains(roles, req.role))
        throw_input("s2c ctl arm", "--role", req.role,
                    "expected one of " + join(roles) + " for the " + s.game + " game");
      if (!contains(s.methods, req.method))
        throw_input("s2c ctl arm", "--method", req.method,
                    s.methods.empty() ? std::string("the console announced no methods")
                                      : "expected one the console announced: " + join(s.methods));
    }
  }
  if (req.command == "annotate" && !contains(outcome_choices(), req.outcome))
    throw_input("s2c ctl annotate", "--outcome", req.outcome, "expected robot, human, draw or void");
  if (req.command == "export" && !contains(export_formats(), req.format))
    throw_input("s2c ctl export", "--format", req.format, "expected csv, json or report");

  const int32_t base_ok = status ? status->commands_accepted : 0;
  const int32_t base_bad = status ? status->commands_rejected : 0;
  sent = true;
  bool published = false;
  if (req.command == "arm") published = op.arm(req.role, req.method);
  else if (req.command == "start") published = op.start();
  else if (req.command == "abort") published = op.abort();
  else if (req.command == "estop") published = op.estop();
  else if (req.command == "reset-estop") published = op.reset_estop();
  else if (req.command == "annotate") published = op.annotate(req.round_id, req.text, req.outcome);
  else if (req.command == "export") published = op.export_trials(req.format);
  if (!published) {
    out << "s2c ctl: could not publish " << req.command << " on " << bus.url() << "\n";
    return 1;
  }
  out << "s2c ctl: sent " << req.command;
  if (req.command == "arm") out << " " << req.role << " " << req.method;
  if (req.command == "export") out << " " << req.format;
  out << " (session " << op.session().value_or(0) << ", seq " << op.last_sent()->seq
      << (op.signing() ? ", signed" : "") << ")\n";

  const int want = expected_event(req.command);
  const RE* answer = nullptr;
  auto decided = [&] {
    for (const RE& e : events)
      if (e.kind == want && (!status || e.session_id == status->session_id || e.session_id == 0)) {
        answer = &e;
        return true;
      }
    if (!status || statuses_after == 0) return false;
    if (status->commands_rejected > base_bad && status->commands_accepted == base_ok) return true;
    if (want < 0 && status->commands_accepted > base_ok) return true;
    return false;
  };
  pump_until(Clock::now() + timeout, decided);
  if (answer) {
    out << "s2c ctl: console: " << describe(*answer) << "\n";
    return 0;
  }
  if (status && statuses_after > 0) {
    if (status->commands_rejected > base_bad && status->commands_accepted == base_ok) {
      out << "s2c ctl: console rejected the command (rejected count " << base_bad << " -> "
          << status->commands_rejected << ", state " << status->state << ")\n";
      return 1;
    }
    if (status->commands_accepted > base_ok) {
      out << "s2c ctl: console accepted the command (state " << status->state << ")\n";
      return 0;
    }
  }
  out << "s2c ctl: no answer from the console within " << req.timeout_s << " s\n";
  return 1;
}

}  // namespace s2c::ui
