#include "ui/operator.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>

namespace s2c::ui {
namespace {
int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

const char* command_name(int8_t command) {
  switch (command) {
    case Cmd::ARM: return "arm";
    case Cmd::START: return "start";
    case Cmd::ABORT: return "abort";
    case Cmd::ESTOP: return "estop";
    case Cmd::ANNOTATE: return "annotate";
    case Cmd::EXPORT: return "export";
    case Cmd::RESET_ESTOP: return "reset-estop";
    case Cmd::HUMAN_INPUT: return "human-input";
    case Cmd::JOB: return "job";
    default: return "?";
  }
}

std::string default_sender(const std::string& tool) {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  const char* user = std::getenv("USER");
  return tool + ":" + (user ? user : "operator") + "@" + host + ":" + std::to_string(getpid());
}

OperatorClient::OperatorClient(comm::Bus& bus, std::string sender, std::optional<comm::HmacKey> key)
    : bus_(bus), sender_(std::move(sender)), key_(std::move(key)), seq_(wall_us()) {}

Cmd OperatorClient::make(int8_t command) {
  Cmd c{};
  c.utime = wall_us();
  c.session_id = session_.value_or(0);
  // Strictly increasing, and never below the wall clock so a restarted
  // sender (same name) stays ahead of its earlier run.
  seq_ = std::max(seq_ + 1, c.utime);
  c.seq = seq_;
  c.sender = sender_;
  c.command = command;
  c.round_id = 0;
  c.human_cmd[0] = c.human_cmd[1] = 0;
  c.nhmac = 0;
  return c;
}

bool OperatorClient::send(Cmd cmd) {
  if (!session_ && cmd.command != Cmd::ESTOP) return false;
  if (key_) comm::sign(cmd, *key_);
  if (!bus_.publish(comm::channel::kOperatorCmd, cmd)) return false;
  last_ = cmd;
  ++sent_;
  return true;
}

bool OperatorClient::arm(const std::string& role, const std::string& method) {
  Cmd c = make(Cmd::ARM);
  c.role = role;
  c.method = method;
  return send(std::move(c));
}
bool OperatorClient::start() { return send(make(Cmd::START)); }
bool OperatorClient::abort() { return send(make(Cmd::ABORT)); }
bool OperatorClient::estop() { return send(make(Cmd::ESTOP)); }
bool OperatorClient::reset_estop() { return send(make(Cmd::RESET_ESTOP)); }

bool OperatorClient::annotate(int32_t round_id, const std::string& text,
                              const std::string& outcome_override) {
  Cmd c = make(Cmd::ANNOTATE);
  c.round_id = round_id;
  c.text = text;
  c.outcome_override = outcome_override;
  return send(std::move(c));
}

bool OperatorClient::export_trials(const std::string& format) {
  Cmd c = make(Cmd::EXPORT);
  c.text = format;
  return send(std::move(c));
}

bool OperatorClient::human_input(float vx, float vy) {
  Cmd c = make(Cmd::HUMAN_INPUT);
  c.human_cmd[0] = vx;
  c.human_cmd[1] = vy;
  return send(std::move(c));
}

bool OperatorClient::job(const std::string& kind, const std::string& config_path) {
  Cmd c = make(Cmd::JOB);
  c.method = kind;
  c.text = config_path;
  return send(std::move(c));
}

}  // namespace s2c::ui
