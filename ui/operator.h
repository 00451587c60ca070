// Operator commands: builds, signs and publishes OPERATOR_CMD for the
// console. One function per action; the ImGui panel's buttons, its keyboard
// shortcuts, the human drive and `s2c ctl` all go through it, so what the
// panel sends is what the tests check.
//
//   OperatorClient op(bus, "ui@host", key);   // key: optional HMAC key
//   op.set_session(status.session_id);        // from CONSOLE_STATUS
//   op.arm("attacker", "s2c"); op.start(); op.estop();
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "backend/comm/auth.h"
#include "backend/comm/bus.h"
#include "backend/comm/messages.h"

namespace s2c::ui {

using Cmd = s2c_lcm::operator_cmd_t;

// "arm", "start", ... for a command code; "?" for an unknown one.
const char* command_name(int8_t command);

class OperatorClient {
 public:
  OperatorClient(comm::Bus& bus, std::string sender, std::optional<comm::HmacKey> key = {});

  // Commands carry this session id; until it is known only e-stop is sent
  // (with session 0: the console accepts e-stop whatever the session).
  void set_session(int64_t session_id) { session_ = session_id; }
  std::optional<int64_t> session() const { return session_; }
  bool signing() const { return key_.has_value(); }
  const std::string& sender() const { return sender_; }

  // Each returns true when the command was published. False (nothing sent)
  // when no session is known yet (except estop) or LCM could not send.
  bool arm(const std::string& role, const std::string& method);
  bool start();
  bool abort();
  bool estop();
  bool reset_estop();
  // round_id 0: the last round. outcome_override: "" | robot | human | draw | void.
  bool annotate(int32_t round_id, const std::string& text, const std::string& outcome_override);
  // format: csv | json | report.
  bool export_trials(const std::string& format);
  // Desired human velocity (m/s, world frame) for the twin.
  bool human_input(float vx, float vy);
  // Launch a background job: kind synthesize | train, config path.
  bool job(const std::string& kind, const std::string& config_path);

  // The last command published (for the panel's status line and tests).
  const std::optional<Cmd>& last_sent() const { return last_; }
  int64_t sent_count() const { return sent_; }
  // The command as it would be sent now (session, next seq, signature).
  Cmd make(int8_t command);

 private:
  bool send(Cmd cmd);
  comm::Bus& bus_;
  std::string sender_;
  std::optional<comm::HmacKey> key_;
  std::optional<int64_t> session_;
  int64_t seq_;
  std::optional<Cmd> last_;
  int64_t sent_ = 0;
};

// "user@host:pid": a sender name that differs between UIs and restarts.
std::string default_sender(const std::string& tool);

}  // namespace s2c::ui
