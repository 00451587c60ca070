// `s2c ctl`: one operator command from a terminal or a script. Waits for
// CONSOLE_STATUS to learn the session (e-stop does not wait), checks the
// request against what the console announced (roles, methods, HMAC), sends
// the command (signed when a key is given) and waits for the console's
// answer: the matching ROUND_EVENT, or a CONSOLE_STATUS whose accepted or
// rejected command count moved.
//
// Exit codes: 0 the console accepted it, 1 it rejected it or did not answer,
// 2 bad input (InputError: unknown method or role, missing key, ...).
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include "backend/comm/auth.h"
#include "backend/comm/bus.h"

namespace s2c::ui {

struct CtlRequest {
  std::string command;            // arm | start | abort | estop | reset-estop | annotate | export
  std::string role, method;       // arm
  int32_t round_id = 0;           // annotate (0: the last round)
  std::string text;               // annotate
  std::string outcome;            // annotate: "" | robot | human | draw | void
  std::string format = "csv";     // export: csv | json | report
  double timeout_s = 5;           // for the status and for the answer
  std::optional<comm::HmacKey> key;
  std::string sender;             // empty: default_sender("ctl")
};

// The commands `s2c ctl` knows, for --help and checks.
const char* const* ctl_commands();

// Runs one request on `bus` (which must not have a receive thread: this
// drains it). Prints what was sent and what the console answered to `out`.
// Returns 0 or 1; throws InputError for bad requests.
int run_ctl(comm::Bus& bus, const CtlRequest& req, std::ostream& out);

}  // namespace s2c::ui
