// `s2c lcm spy|echo|stats`: look at the LCM bus (or a recorded .lcmlog)
// without Java. spy: a table per channel refreshed every second; echo: each
// message of one channel as a JSON line (backend/comm/json.h); stats: rate,
// jitter and loss per channel over a window, printed once.
// `s2c lcm relay`: serves the bus to remote LCM programs over tcpq://
// (backend/comm/relay.h).
//
// Loss comes from a counter in the message where its type has one: seq
// (robot_cmd_t), tick (robot_state_t; trial_state_t within a round) or the
// sample time (tracker_pose_t per tracker_id, console_status_t). The counter's
// usual step is the median of its increases; an increase of k steps is k - 1
// lost messages. A counter that goes back (a new round, a restarted sender)
// starts again and is not loss; one that does not move (trial_state_t.tick
// while idle) is not loss either.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/serve_bus.h"
#include "app/stop_signal.h"
#include "backend/base/error.h"
#include "backend/comm/bus.h"
#include "backend/comm/json.h"
#include "backend/comm/log.h"
#include "backend/comm/relay.h"

namespace s2c::app {
namespace {

// The console's bus as the packaged systemd unit starts it.
constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=1";

const std::vector<std::string>& known_channels() {
  static const std::vector<std::string> v = {
      comm::channel::kTrialState, comm::channel::kRoundEvent, comm::channel::kConsoleStatus,
      comm::channel::kOperatorCmd, comm::channel::kRobotState, comm::channel::kRobotCmd,
      comm::channel::kTrackerPose, comm::channel::kBusClients};
  return v;
}

struct LcmOptions {
  std::string url = kDefaultUrl;
  std::string log;
  std::string channel;
  double seconds = -1;   // -1: the command's default
  double interval = 1;   // spy: seconds between tables
  bool once = false;     // spy: one table after --seconds
  int64_t count = 0;     // echo: stop after this many messages (0: no limit)
  bool envelope = false;  // echo: {"channel","utime","type","message"}
  bool json = false;      // stats: one JSON object per stream
  // relay
  std::string listen = "127.0.0.1:7700";
  std::vector<std::string> allow;  // empty: comm::relay_default_allow()
  std::vector<std::string> read_only = comm::relay_default_read_only();
  int64_t queue_bytes = int64_t(4) << 20;
  double status_s = 10;  // seconds between status lines (0: none)
};

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// ---- where the messages come from -----------------------------------------

struct Msg {
  const std::string& channel;
  int64_t utime;  // receive time (live) or the log's event time
  const uint8_t* data;
  size_t size;
};

// The .lcmlog a URL or --log names ("" for a live bus).
std::string log_path(const LcmOptions& o) {
  if (!o.log.empty()) return o.log;
  if (o.url.rfind("file://", 0) == 0) {
    std::string rest = o.url.substr(7);
    std::string path = rest.substr(0, rest.find('?'));
    if (rest.find("mode=w") != std::string::npos || rest.find("mode=a") != std::string::npos)
      throw_input("--url", "url", o.url, "a file:// URL is read here (mode=r)");
    if (path.empty()) throw_input("--url", "url", o.url, "expected file://PATH of an .lcmlog");
    return path;
  }
  return "";
}

struct Span {
  int64_t start_us = 0, end_us = 0;  // the window the messages were collected over
  bool from_log = false;
};

// Feeds every message to on_msg until the window of `seconds` ends (<= 0:
// until Ctrl-C, or the end of a log), on_msg returns false, or Ctrl-C.
// Live, on_tick(now) runs after every wait of at most 100 ms.
Span pump(const LcmOptions& o, double seconds, const std::function<bool(const Msg&)>& on_msg,
          const std::function<void(int64_t)>& on_tick = {}) {
  StopOnSignal stop;
  Span span;
  const std::string path = log_path(o);
  if (!path.empty()) {
    span.from_log = true;
    comm::LogReader in(path);
    bool first = true;
    while (auto ev = in.next()) {
      if (first) span.start_us = span.end_us = ev->utime, first = false;
      if (seconds > 0 && ev->utime - span.start_us > int64_t(seconds * 1e6)) break;
      span.end_us = std::max(span.end_us, ev->utime);
      if (!on_msg(Msg{ev->channel, ev->utime, ev->data.data(), ev->data.size()})) break;
      if (stop.flag().load()) break;
    }
    return span;
  }
  comm::Bus bus(o.url);
  bool more = true;
  bus.subscribe_raw(".*", [&](const comm::RawMessage& m) {
    if (more) more = on_msg(Msg{m.channel, m.recv_utime, m.data, m.size});
  });
  span.start_us = wall_us();
  const int64_t deadline = seconds > 0 ? span.start_us + int64_t(seconds * 1e6) : INT64_MAX;
  while (more && !stop.flag().load()) {
    const int64_t now = wall_us();
    if (now >= deadline) break;
    bus.handle(int(std::clamp<int64_t>((deadline - now) / 1000, 1, 100)));
    if (on_tick) on_tick(wall_us());
  }
  span.end_us = std::min(wall_us(), deadline);
  return span;
}

std::string decode_type(const std::string& channel, const Msg& m) {
  std::string t = comm::channel_type(channel);
  return t.empty() ? comm::type_of(m.data, m.size) : t;
}

// ---- per-channel accounting (spy and stats) -------------------------------

// One sequence of counter values (a channel, or a channel's tracker_id).
struct Stream {
  std::string name, type, counter;  // counter: "seq", "tick", "utime" or ""
  int64_t count = 0;
  std::vector<int64_t> times;    // receive times (us)
  std::vector<int64_t> increases;  // positive counter differences
  std::optional<int64_t> last, last_round;

  int64_t lost() const {
    if (increases.empty()) return 0;
    std::vector<int64_t> d = increases;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    const double step = double(d[d.size() / 2]);
    int64_t n = 0;
    for (int64_t x : increases) n += std::max<int64_t>(0, std::llround(double(x) / step) - 1);
    return n;
  }
};

struct Channel {
  std::string name, type;
  int64_t count = 0, errors = 0, bytes = 0, last_size = 0, last_us = 0;
  int64_t count_at_table = 0;  // spy: count when the last table was printed
  std::string last_error;
};

// BUS_CLIENTS: the latest report of each bus server ("relay 127.0.0.1:7700").
struct RemoteClients {
  struct Report {
    int64_t recv_us = 0;
    s2c_lcm::bus_clients_t m{};
  };
  std::map<std::string, Report> by_server;

  void add(const Msg& m) {
    Report r;
    if (comm::decode(m.data, m.size, r.m) != comm::DecodeStatus::ok) return;
    r.recv_us = m.utime;
    by_server[r.m.server + " " + r.m.listen] = std::move(r);
  }
};

class Accounting {
 public:
  explicit Accounting(bool track_streams) : track_(track_streams) {}

  void add(const Msg& m) {
    Channel& c = channels_[m.channel];
    if (c.name.empty()) c.name = m.channel;
    const std::string type = decode_type(m.channel, m);
    if (c.type.empty()) c.type = type.empty() ? "?" : type;
    ++c.count;
    c.bytes += int64_t(m.size);
    c.last_size = int64_t(m.size);
    c.last_us = m.utime;
    if (m.channel == comm::channel::kBusClients) remote_.add(m);
    comm::Json j;
    if (type.empty()) {
      ++c.errors;
      c.last_error = "no s2c type has this fingerprint";
    } else {
      try {
        j = comm::to_json(m.data, m.size, type);
      } catch (const comm::DecodeError& e) {
        ++c.errors;
        c.last_error = e.what();
      }
    }
    if (!track_) return;
    std::string key = m.channel, counter;
    if (!j.is_null()) {
      if (type == "tracker_pose_t") key += "[" + j["tracker_id"].get<std::string>() + "]";
      counter = counter_of(type);
    }
    Stream& s = streams_[key];
    if (s.name.empty()) s.name = key, s.type = c.type, s.counter = counter;
    ++s.count;
    s.times.push_back(m.utime);
    if (j.is_null() || counter.empty()) return;
    const int64_t v = j[counter].get<int64_t>();
    std::optional<int64_t> round;
    if (type == "trial_state_t") round = j["round_id"].get<int64_t>();
    if (s.last && round == s.last_round && v > *s.last) s.increases.push_back(v - *s.last);
    s.last = v;
    s.last_round = round;
  }

  std::map<std::string, Channel>& channels() { return channels_; }
  const std::map<std::string, Stream>& streams() const { return streams_; }
  const RemoteClients& remote() const { return remote_; }

  static std::string counter_of(const std::string& type) {
    if (type == "robot_cmd_t") return "seq";
    if (type == "robot_state_t" || type == "trial_state_t") return "tick";
    if (type == "tracker_pose_t" || type == "console_status_t") return "utime";
    return "";
  }

 private:
  bool track_;
  std::map<std::string, Channel> channels_;
  std::map<std::string, Stream> streams_;
  RemoteClients remote_;
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// ---- spy ---------------------------------------------------------------------

// The "remote clients" table under the channel table: one row per client of
// each bus server heard on BUS_CLIENTS ("!" after a lag over
// comm::kBusClientLagWarnMs), then the server's totals and the report's age.
void print_remote_clients(const RemoteClients& rc, int64_t now_us) {
  if (rc.by_server.empty()) return;
  std::printf("\nremote clients (%s)\n", comm::channel::kBusClients);
  std::printf("%-24s %-21s %6s %8s %10s %8s %7s %9s  %s\n", "SERVER", "PEER", "ID", "UP_S", "QUEUE_B", "SENT",
              "REFUSED", "LAG_MS", "CHANNELS");
  for (const auto& [name, r] : rc.by_server) {
    if (r.m.clients.empty()) std::printf("%-24s (no clients)\n", name.c_str());
    for (const auto& c : r.m.clients) {
      std::string chans;
      for (const auto& ch : c.channels) chans += (chans.empty() ? "" : ",") + ch;
      const bool late = c.lag_ms > comm::kBusClientLagWarnMs;
      std::printf("%-24s %-21s %6lld %8s %10lld %8lld %7lld %9s  %s\n", name.c_str(), c.peer.c_str(),
                  (long long)c.id, fmt("%.0f", double(r.m.utime - c.connected_utime) * 1e-6).c_str(),
                  (long long)c.queue_bytes, (long long)c.sent, (long long)c.refused,
                  (fmt("%.1f", c.lag_ms) + (late ? " !" : "")).c_str(), chans.empty() ? "-" : chans.c_str());
    }
    std::printf("  %s: %lld accepted, %lld dropped slow, %lld dropped bad, queue limit %lld bytes; report %s ms old\n",
                name.c_str(), (long long)r.m.accepted, (long long)r.m.dropped_slow, (long long)r.m.dropped_bad,
                (long long)(r.m.clients.empty() ? 0 : r.m.clients[0].queue_limit),
                fmt("%.0f", double(now_us - r.recv_us) / 1000.0).c_str());
  }
}

void print_spy_table(Accounting& acc, double rate_window_s, int64_t now_us, const std::string& title) {
  std::printf("%s\n", title.c_str());
  std::printf("%-16s %-18s %9s %9s %9s %7s %8s\n", "CHANNEL", "TYPE", "RATE_HZ", "AGE_MS", "SIZE", "COUNT",
              "ERRORS");
  if (acc.channels().empty()) std::printf("(no messages yet)\n");
  for (auto& [name, c] : acc.channels()) {
    const double rate = rate_window_s > 0 ? double(c.count - c.count_at_table) / rate_window_s : 0.0;
    c.count_at_table = c.count;
    std::printf("%-16s %-18s %9s %9s %9lld %7lld %8lld\n", name.c_str(), c.type.c_str(), fmt("%.1f", rate).c_str(),
                fmt("%.0f", double(now_us - c.last_us) / 1000.0).c_str(), (long long)c.last_size,
                (long long)c.count, (long long)c.errors);
  }
  for (auto& [name, c] : acc.channels())
    if (c.errors > 0) std::printf("  %s: last error: %s\n", name.c_str(), c.last_error.c_str());
  print_remote_clients(acc.remote(), now_us);
  std::fflush(stdout);
}

void run_spy(const LcmOptions& o) {
  if (o.interval <= 0) throw_input("--interval", "seconds", std::to_string(o.interval), "expected > 0");
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  double seconds = o.seconds;
  if (seconds < 0) seconds = o.once ? 2 : 0;
  Accounting acc(false);
  const bool from_log = !log_path(o).empty();
  int64_t start = wall_us(), last_table = start;
  auto on_tick = [&](int64_t now) {
    if (o.once || now - last_table < int64_t(o.interval * 1e6)) return;
    if (tty) std::printf("\033[H\033[J");
    print_spy_table(acc, double(now - last_table) * 1e-6, now,
                    "s2c lcm spy: " + o.url + "  (" + fmt("%.0f", double(now - start) * 1e-6) +
                        " s; Ctrl-C stops)");
    if (!tty) std::printf("\n");
    last_table = now;
  };
  Span span = pump(
      o, seconds, [&](const Msg& m) { return acc.add(m), true; }, on_tick);
  if (from_log) {
    print_spy_table(acc, double(span.end_us - span.start_us) * 1e-6, span.end_us,
                    "s2c lcm spy: " + log_path(o) + "  (" +
                        fmt("%.1f", double(span.end_us - span.start_us) * 1e-6) +
                        " s of log; rate over the log, age at its end)");
  } else if (o.once) {
    print_spy_table(acc, double(span.end_us - span.start_us) * 1e-6, span.end_us,
                    "s2c lcm spy: " + o.url + "  (" + fmt("%.1f", seconds) + " s)");
  }
}

// ---- echo ----------------------------------------------------------------------

void check_channel(const std::string& ch) {
  if (!comm::channel_type(ch).empty()) return;
  std::string names;
  for (const auto& c : known_channels()) names += (names.empty() ? "" : ", ") + c;
  throw_input("s2c lcm echo", "CHANNEL", ch, "expected one of " + names);
}

void run_echo(const LcmOptions& o) {
  check_channel(o.channel);
  if (o.count < 0) throw_input("--count", "count", std::to_string(o.count), "expected >= 0");
  const std::string type = comm::channel_type(o.channel);
  int64_t printed = 0, errors = 0;
  pump(o, o.seconds < 0 ? 0 : o.seconds, [&](const Msg& m) {
    if (m.channel != o.channel) return true;
    try {
      comm::Json j = comm::to_json(m.data, m.size, type);
      if (o.envelope)
        j = comm::Json{{"channel", m.channel}, {"utime", m.utime}, {"type", type}, {"message", std::move(j)}};
      std::string line = comm::json_line(j);
      line += '\n';
      std::fwrite(line.data(), 1, line.size(), stdout);
      std::fflush(stdout);
      ++printed;
    } catch (const comm::DecodeError& e) {
      ++errors;
      std::fprintf(stderr, "s2c lcm echo: %s: %s\n", m.channel.c_str(), e.what());
    }
    return o.count == 0 || printed < o.count;
  });
  if (errors > 0) std::fprintf(stderr, "s2c lcm echo: %lld message(s) did not decode\n", (long long)errors);
}

// ---- stats -----------------------------------------------------------------------

struct Row {
  std::string stream, type, counter;
  int64_t count = 0, lost = 0, errors = 0;
  double rate_hz = 0, period_ms = 0, jitter_ms = 0, max_gap_ms = 0;
};

Row row_of(const Stream& s, double span_s) {
  Row r;
  r.stream = s.name;
  r.type = s.type;
  r.counter = s.counter;
  r.count = s.count;
  r.lost = s.lost();
  r.rate_hz = span_s > 0 ? double(s.count) / span_s : 0;
  if (s.times.size() >= 2) {
    std::vector<double> gaps;
    for (size_t i = 1; i < s.times.size(); ++i) gaps.push_back(double(s.times[i] - s.times[i - 1]) * 1e-3);
    double mean = 0;
    for (double g : gaps) mean += g;
    mean /= double(gaps.size());
    double var = 0;
    for (double g : gaps) var += (g - mean) * (g - mean);
    r.period_ms = mean;
    r.jitter_ms = std::sqrt(var / double(gaps.size()));
    r.max_gap_ms = *std::max_element(gaps.begin(), gaps.end());
  }
  return r;
}

void run_stats(const LcmOptions& o) {
  const bool from_log = !log_path(o).empty();
  const double seconds = o.seconds < 0 ? (from_log ? 0 : 5) : o.seconds;
  if (!from_log && seconds <= 0) throw_input("--seconds", "seconds", fmt("%g", seconds), "expected > 0 on a live bus");
  Accounting acc(true);
  Span span = pump(o, seconds, [&](const Msg& m) { return acc.add(m), true; });
  const double span_s = from_log ? double(span.end_us - span.start_us) * 1e-6 : seconds;
  std::vector<Row> rows;
  for (const auto& [key, s] : acc.streams()) rows.push_back(row_of(s, span_s));
  for (auto& r : rows) {  // errors belong to the channel: shown on its first row
    auto it = acc.channels().find(r.stream.substr(0, r.stream.find('[')));
    if (it != acc.channels().end()) r.errors = std::exchange(it->second.errors, 0);
  }
  if (o.json) {
    for (const auto& r : rows) {
      comm::Json j{{"stream", r.stream},       {"type", r.type},
                   {"count", r.count},         {"rate_hz", r.rate_hz},
                   {"period_ms", r.period_ms}, {"jitter_ms", r.jitter_ms},
                   {"max_gap_ms", r.max_gap_ms}, {"counter", r.counter},
                   {"lost", r.lost},           {"errors", r.errors},
                   {"window_s", span_s}};
      std::printf("%s\n", comm::json_line(j).c_str());
    }
    return;
  }
  std::printf("s2c lcm stats: %s, %.1f s%s\n", from_log ? log_path(o).c_str() : o.url.c_str(), span_s,
              from_log ? " of log" : "");
  std::printf("%-22s %-18s %7s %8s %9s %9s %10s %-7s %6s %6s %6s\n", "STREAM", "TYPE", "COUNT", "RATE_HZ",
              "PERIOD_MS", "JITTER_MS", "MAX_GAP_MS", "COUNTER", "LOST", "LOSS%", "ERRORS");
  if (rows.empty()) std::printf("(no messages)\n");
  for (const auto& r : rows) {
    const bool has = !r.counter.empty();
    const double pct = has && r.count + r.lost > 0 ? 100.0 * double(r.lost) / double(r.count + r.lost) : 0;
    std::printf("%-22s %-18s %7lld %8s %9s %9s %10s %-7s %6s %6s %6lld\n", r.stream.c_str(), r.type.c_str(),
                (long long)r.count, fmt("%.1f", r.rate_hz).c_str(), fmt("%.2f", r.period_ms).c_str(),
                fmt("%.2f", r.jitter_ms).c_str(), fmt("%.1f", r.max_gap_ms).c_str(), has ? r.counter.c_str() : "-",
                has ? std::to_string(r.lost).c_str() : "-", has ? fmt("%.1f", pct).c_str() : "-",
                (long long)r.errors);
  }
}

// ---- relay -----------------------------------------------------------------------

void run_relay(const LcmOptions& o) {
  if (o.url.rfind("file://", 0) == 0)
    throw_input("--lcm", "url", o.url, "a live bus (memq://, udpm://...), not a log");
  if (o.status_s < 0) throw_input("--status", "seconds", fmt("%g", o.status_s), "expected >= 0");
  comm::RelayOptions r;
  r.listen = o.listen;
  if (!o.allow.empty()) r.allow = o.allow;
  r.read_only = o.read_only;
  r.queue_bytes = o.queue_bytes;
  comm::Bus bus(o.url);
  comm::Relay relay(bus, r);
  auto joined = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& a : v) s += (s.empty() ? "" : " ") + a;
    return s.empty() ? std::string("none") : s;
  };
  std::printf("s2c lcm relay: listening on %s for tcpq:// clients, bus %s, allow %s, read-only %s, queue %lld "
              "bytes per client\n",
              relay.address().c_str(), o.url.c_str(), joined(r.allow).c_str(), joined(r.read_only).c_str(),
              (long long)r.queue_bytes);
  std::fflush(stdout);
  auto line = [&](const char* what) {
    const auto st = relay.stats();
    std::printf("s2c lcm relay: %s: %lld client(s), %lld accepted, %lld dropped slow, %lld dropped bad, "
                "%lld sent, %lld published, %lld refused\n",
                what, (long long)st.clients, (long long)st.accepted, (long long)st.dropped_slow,
                (long long)st.dropped_bad, (long long)st.sent, (long long)st.published, (long long)st.refused);
    for (const auto& c : relay.clients())
      std::printf("  client %lld %s: %lld sent, %lld queued bytes, oldest queued %.1f ms, lag %.1f ms (max %.1f)\n",
                  (long long)c.id, c.peer.c_str(), (long long)c.sent, (long long)c.queued_bytes,
                  double(c.lag_us) / 1000.0, double(c.last_lag_us) / 1000.0, double(c.max_lag_us) / 1000.0);
    std::fflush(stdout);
  };
  serve_bus(bus, o.seconds, o.status_s, line);
  relay.stop();
  line("stopped");
}

}  // namespace

void add_lcm_command(CLI::App& app) {
  static LcmOptions o;
  auto* cmd = app.add_subcommand("lcm", "Look at the LCM bus or an .lcmlog: spy, echo, stats (no Java); relay it over TCP");
  cmd->require_subcommand(1);
  cmd->footer(
      "The bus is --url (default: the console's, " + std::string(kDefaultUrl) +
      "; development machines: udpm:// only inside tests/tools/lcm-netns), or a recorded round: "
      "--log PATH or --url file://PATH. Bad input (an unknown channel, a bad URL, a missing log) exits 2.");
  auto source = [&](CLI::App* c) {
    auto* url = c->add_option("--url", o.url, "LCM URL: udpm://GROUP:PORT?ttl=N, memq://, or file://PATH of an .lcmlog")
                    ->capture_default_str();
    c->add_option("--log", o.log, "read this .lcmlog (a recorded round) instead of the bus")->excludes(url);
  };

  auto* spy = cmd->add_subcommand("spy", "Live table per channel: type, rate, age, size, count, decode errors; "
                                         "the remote clients of bus servers (BUS_CLIENTS)");
  source(spy);
  spy->add_option("--interval", o.interval, "seconds between tables")->capture_default_str();
  spy->add_option("--seconds", o.seconds, "stop after this many seconds (default: Ctrl-C; 2 with --once)");
  spy->add_flag("--once", o.once, "print one table after --seconds, for scripts");
  spy->footer("On a terminal the table is redrawn in place; otherwise (a pipe, a file) each table is printed\n"
              "after the previous one. On a log: one table for the whole log. When `s2c lcm relay` or\n"
              "`s2c foxglove` run on the bus, a \"remote clients\" table follows from their BUS_CLIENTS\n"
              "reports: peer, time connected, queued bytes, messages sent, refused, lag (age of the oldest\n"
              "message still queued for it; \"!\" past 500 ms) and what it subscribed to.");
  spy->callback([] { run_spy(o); });

  auto* echo = cmd->add_subcommand("echo", "Each message of one channel as one JSON line on stdout");
  echo->add_option("CHANNEL", o.channel, "TRIAL_STATE, ROUND_EVENT, CONSOLE_STATUS, OPERATOR_CMD, ROBOT_STATE, "
                                         "ROBOT_CMD, TRACKER_POSE or BUS_CLIENTS")
      ->required();
  source(echo);
  echo->add_option("--count", o.count, "stop after this many messages (0: no limit)")->capture_default_str();
  echo->add_option("--seconds", o.seconds, "stop after this many seconds (default: Ctrl-C, or the log's end)");
  echo->add_flag("--envelope", o.envelope, "wrap each message: {\"channel\",\"utime\",\"type\",\"message\"}");
  echo->footer("Fields as in assets/lcmtypes/*.lcm; floats print as the shortest decimal that reads back\n"
               "exactly, non-finite ones as \"NaN\", \"Infinity\", \"-Infinity\". A message that does not decode\n"
               "is reported on stderr and skipped.");
  echo->callback([] { run_echo(o); });

  auto* stats = cmd->add_subcommand("stats", "Per channel over a window: rate, period jitter, max gap, loss");
  source(stats);
  stats->add_option("--seconds", o.seconds, "window (default: 5 s live, the whole log)");
  stats->add_flag("--json", o.json, "one JSON object per stream instead of the table");
  stats->footer("Loss is counted from gaps in a counter where the type has one: seq (ROBOT_CMD), tick\n"
                "(ROBOT_STATE; TRIAL_STATE within a round), the sample time (TRACKER_POSE per tracker,\n"
                "CONSOLE_STATUS). Jitter is the standard deviation of the receive intervals. Loss from the\n"
                "sample time is an estimate: a sender whose samples fall on a coarser clock (the twin's 90 Hz\n"
                "trackers on its 100 Hz loop) skips a tick now and then, which counts as a lost sample.");
  stats->callback([] { run_stats(o); });

  auto* relay = cmd->add_subcommand("relay", "Serve the bus to remote LCM programs over TCP (tcpq://HOST:PORT)");
  relay->add_option("--lcm,--url", o.url, "the bus to relay: udpm://GROUP:PORT?ttl=N or memq://")->capture_default_str();
  relay->add_option("--listen", o.listen, "HOST:PORT to listen on (IPv4 or localhost; 0 picks a free port)")
      ->capture_default_str();
  relay->add_option("--allow", o.allow,
                    "channel pattern (a regular expression matching the whole name) remote clients may receive "
                    "and publish; repeatable (default: TRIAL_STATE ROUND_EVENT CONSOLE_STATUS OPERATOR_CMD)");
  relay->add_option("--read-only", o.read_only,
                    "channel pattern remote clients may receive but not publish; repeatable (default: BUS_CLIENTS, "
                    "the servers' own reports)")
      ->capture_default_str();
  relay->add_option("--queue-bytes", o.queue_bytes, "bytes waiting per client before it is dropped as too slow")
      ->capture_default_str();
  relay->add_option("--seconds", o.seconds, "stop after this many seconds (default: Ctrl-C)");
  relay->add_option("--status", o.status_s, "seconds between status lines (0: none)")->capture_default_str();
  relay->footer(
      "Each client gets the bus's messages on channels that are both allowed (or read-only) and subscribed\n"
      "to (its own lcm subscribe() calls); what it publishes on an allowed, not read-only channel goes onto\n"
      "the bus as-is (operator\n"
      "commands stay signed by their sender; the console checks them). A client whose queue passes\n"
      "--queue-bytes is dropped; the bus is never slowed. Listens on loopback unless --listen names\n"
      "another address: from another machine, tunnel it (ssh -L 7700:localhost:7700 field-pc) and run\n"
      "s2c ui --lcm tcpq://127.0.0.1:7700. See docs/UI.md.");
  relay->callback([] { run_relay(o); });
}

}  // namespace s2c::app
