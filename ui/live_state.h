// What the UI knows about the console: the latest TRIAL_STATE, CONSOLE_STATUS
// and ROUND_EVENTs, plus the history the overlays draw (both players' trails,
// the filter's interventions along the robot's trail, the plotted series) and
// the rate and staleness of the UI's own inputs. Pure data: fed by Bus
// handlers live (attach) or by a log replay (on_* with the message's time),
// read by the renderer and the operator panel. Single-threaded: the owner
// drains the bus on the thread that draws.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "backend/comm/bus.h"
#include "backend/comm/link_health.h"
#include "backend/comm/messages.h"

namespace s2c::ui {

struct TrailPoint {
  float x = 0, y = 0;
  double t = 0;      // s (message time)
  int8_t mode = 0;   // filter mode at that point (robot trail only)
};

// A time series over a sliding window.
struct Series {
  std::deque<std::pair<double, float>> points;  // (t in s, value)
  void add(double t, float v, double window_s);
  void clear() { points.clear(); }
};

struct LiveOptions {
  double trail_s = 10;        // keep trail points this long (s)
  double plot_s = 8;          // keep plotted points this long (s)
  double trail_step_m = 0.02; // new trail point after this much motion
  size_t max_events = 20;     // round events kept for the panel
};

class LiveState {
 public:
  explicit LiveState(LiveOptions o = {});

  // `now_us`: the time base of link health (steady clock live, message time in replays).
  void on_trial_state(const s2c_lcm::trial_state_t& m, int64_t now_us);
  void on_console_status(const s2c_lcm::console_status_t& m, int64_t now_us);
  void on_round_event(const s2c_lcm::round_event_t& m, int64_t now_us);
  // A bus server's report of its remote clients (BUS_CLIENTS).
  void on_bus_clients(const s2c_lcm::bus_clients_t& m, int64_t now_us);

  // Subscribes TRIAL_STATE, CONSOLE_STATUS, ROUND_EVENT and BUS_CLIENTS on `bus`; the
  // handlers run when the owner calls bus.drain()/handle().
  void attach(comm::Bus& bus);
  void detach(comm::Bus& bus);

  bool has_trial() const { return has_trial_; }
  const s2c_lcm::trial_state_t& trial() const { return trial_; }
  bool has_status() const { return has_status_; }
  const s2c_lcm::console_status_t& status() const { return status_; }
  const std::deque<s2c_lcm::round_event_t>& events() const { return events_; }
  // The session the console announced (from CONSOLE_STATUS, else TRIAL_STATE).
  std::optional<int64_t> session_id() const;
  // The round an annotation refers to: the last finished or aborted one
  // (0 when none has finished yet: "the last one" for the console).
  int32_t last_round_id() const { return last_round_; }

  const std::vector<TrailPoint>& robot_trail() const { return trail_[0]; }
  const std::vector<TrailPoint>& human_trail() const { return trail_[1]; }
  // Robot positions where the filter did not pass the task action.
  const std::vector<TrailPoint>& interventions() const { return marks_; }

  // Plotted series, time in seconds of message time.
  const Series& q_hat() const { return s_q_; }
  const Series& value() const { return s_v_; }
  const Series& threshold() const { return s_thr_; }
  const Series& robot_margin() const { return s_mr_; }          // min(solo, coupled)
  const Series& human_margin() const { return s_mh_; }
  const Series& hull_distance() const { return s_hull_; }
  const Series& human_speed() const { return s_hs_; }
  double latest_t() const { return latest_t_; }  // time of the newest TRIAL_STATE (s)

  // The UI's inputs (TRIAL_STATE, CONSOLE_STATUS, ROUND_EVENT): rate and age at `now_us`.
  std::vector<s2c_lcm::link_health_t> ui_links(int64_t now_us) const {
    return links_.snapshot(now_us);
  }
  // The latest BUS_CLIENTS report of each server (by "server listen") heard
  // within `max_age_us` of `now_us`: a server that stopped reporting drops out.
  std::vector<s2c_lcm::bus_clients_t> bus_clients(int64_t now_us, int64_t max_age_us = 5'000'000) const;
  int64_t trial_states() const { return n_trial_; }
  int64_t last_message_us() const { return last_us_; }

  void clear_history();

 private:
  LiveOptions o_;
  bool has_trial_ = false, has_status_ = false;
  s2c_lcm::trial_state_t trial_{};
  s2c_lcm::console_status_t status_{};
  std::deque<s2c_lcm::round_event_t> events_;
  int32_t last_round_ = 0;
  std::vector<TrailPoint> trail_[2];
  std::vector<TrailPoint> marks_;
  Series s_q_, s_v_, s_thr_, s_mr_, s_mh_, s_hull_, s_hs_;
  double latest_t_ = 0;
  int64_t n_trial_ = 0, last_us_ = 0;
  comm::LinkMonitor links_;
  std::map<std::string, std::pair<int64_t, s2c_lcm::bus_clients_t>> bus_clients_;  // key -> (received, report)
  std::vector<comm::Bus::SubscriptionId> subs_;
};

// Seconds of a message time in microseconds.
inline double seconds(int64_t utime) { return double(utime) * 1e-6; }

}  // namespace s2c::ui
