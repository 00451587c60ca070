// `s2c ctl`: send one operator command to the console from a terminal or a
// script and print its answer (ui/ctl.h). Exit 0 accepted, 1 rejected or no
// answer, 2 bad input.
#include <iostream>

#include "app/commands.h"
#include "backend/base/error.h"
#include "backend/comm/auth.h"
#include "backend/comm/bus.h"
#include "ui/ctl.h"

namespace s2c::app {
namespace {

struct CtlOptions {
  std::string lcm, key, sender;
  double timeout = 5;
  ui::CtlRequest req;
};

void run(CtlOptions& o, const std::string& command) {
  o.req.command = command;
  o.req.timeout_s = o.timeout;
  o.req.sender = o.sender;
  if (!o.key.empty()) o.req.key = comm::HmacKey::from_file(o.key);
  comm::Bus bus(o.lcm);
  set_exit_code(ui::run_ctl(bus, o.req, std::cout));
}

}  // namespace

void add_ctl_command(CLI::App& app) {
  static CtlOptions o;
  auto* ctl = app.add_subcommand("ctl", "Send one operator command to the console and print its answer");
  ctl->require_subcommand(1);
  ctl->footer("Exit codes: 0 the console accepted the command, 1 it rejected it or did not answer,\n"
              "2 bad input. Commands other than estop wait for CONSOLE_STATUS to learn the session.");
  auto common = [&](CLI::App* c) {
    c->add_option("--lcm", o.lcm, "LCM URL of the console")->required();
    c->add_option("--key", o.key, "HMAC key file (when the console requires signed commands)");
    c->add_option("--timeout", o.timeout, "seconds to wait for the status and for the answer")
        ->capture_default_str();
    c->add_option("--sender", o.sender, "sender name (default: ctl:user@host:pid)");
  };
  auto* arm = ctl->add_subcommand("arm", "Arm a round: the robot's role and the method it plays");
  common(arm);
  arm->add_option("--role", o.req.role, "attacker | defender (asymmetric), player0 | player1")->required();
  arm->add_option("--method", o.req.method, "a method from CONSOLE_STATUS.methods")->required();
  arm->callback([] { run(o, "arm"); });

  auto* start = ctl->add_subcommand("start", "Start the armed round (countdown, then run)");
  common(start);
  start->callback([] { run(o, "start"); });

  auto* abort = ctl->add_subcommand("abort", "Abort the round in progress");
  common(abort);
  abort->callback([] { run(o, "abort"); });

  auto* estop = ctl->add_subcommand("estop", "Emergency stop (always accepted; does not wait for a status)");
  common(estop);
  estop->callback([] { run(o, "estop"); });

  auto* reset = ctl->add_subcommand("reset-estop", "Clear the emergency stop");
  common(reset);
  reset->callback([] { run(o, "reset-estop"); });

  auto* ann = ctl->add_subcommand("annotate", "Annotate a round: a note and an outcome override");
  common(ann);
  ann->add_option("--round", o.req.round_id, "round id (0: the last round)")->capture_default_str();
  ann->add_option("--text", o.req.text, "the note");
  ann->add_option("--outcome", o.req.outcome, "outcome override: robot | human | draw | void");
  ann->callback([] { run(o, "annotate"); });

  auto* exp = ctl->add_subcommand("export", "Ask the console to export the trial store");
  common(exp);
  exp->add_option("--format", o.req.format, "csv | json | report")->capture_default_str();
  exp->callback([] { run(o, "export"); });
}

}  // namespace s2c::app
