#include "ui/live_state.h"

#include <algorithm>
#include <cmath>

namespace s2c::ui {

void Series::add(double t, float v, double window_s) {
  points.emplace_back(t, v);
  while (!points.empty() && points.front().first < t - window_s) points.pop_front();
}

LiveState::LiveState(LiveOptions o) : o_(o) {
  links_.watch(comm::channel::kTrialState);
  links_.watch(comm::channel::kConsoleStatus);
  links_.watch(comm::channel::kRoundEvent);
}

std::optional<int64_t> LiveState::session_id() const {
  if (has_status_) return status_.session_id;
  if (has_trial_) return trial_.session_id;
  return std::nullopt;
}

void LiveState::clear_history() {
  for (auto& t : trail_) t.clear();
  marks_.clear();
  for (Series* s : {&s_q_, &s_v_, &s_thr_, &s_mr_, &s_mh_, &s_hull_, &s_hs_}) s->clear();
}

namespace {
void forget_before(std::vector<TrailPoint>& trail, double t) {
  size_t drop = 0;
  while (drop < trail.size() && trail[drop].t < t) ++drop;
  if (drop) trail.erase(trail.begin(), trail.begin() + long(drop));
}

void add_trail(std::vector<TrailPoint>& trail, const TrailPoint& p, double step_m, double keep_s,
               bool force) {
  forget_before(trail, p.t - keep_s);
  if (!trail.empty() && !force) {
    const TrailPoint& last = trail.back();
    if (std::hypot(p.x - last.x, p.y - last.y) < step_m && p.t - last.t < 0.25) return;
  }
  trail.push_back(p);
}
}  // namespace

void LiveState::on_trial_state(const s2c_lcm::trial_state_t& m, int64_t now_us) {
  links_.record(comm::channel::kTrialState, comm::Reject::none, now_us);
  last_us_ = now_us;
  const double t = seconds(m.utime);
  const bool new_round = has_trial_ && m.round_id != trial_.round_id;
  const bool started = has_trial_ && m.phase == s2c_lcm::trial_state_t::PHASE_RUNNING &&
                       trial_.phase != s2c_lcm::trial_state_t::PHASE_RUNNING;
  const bool rewound = has_trial_ && t < latest_t_ - 1.0;
  if (new_round || started || rewound) clear_history();
  const bool mode_changed = has_trial_ && m.filter.mode != trial_.filter.mode;
  trial_ = m;
  has_trial_ = true;
  ++n_trial_;
  latest_t_ = t;

  TrailPoint r{m.robot.position[0], m.robot.position[1], t, m.filter.mode};
  TrailPoint h{m.human.position[0], m.human.position[1], t, 0};
  add_trail(trail_[0], r, o_.trail_step_m, o_.trail_s, mode_changed);
  add_trail(trail_[1], h, o_.trail_step_m, o_.trail_s, false);
  const bool running = m.phase == s2c_lcm::trial_state_t::PHASE_RUNNING;
  if (running && m.filter.mode != s2c_lcm::filter_record_t::MODE_PASS)
    add_trail(marks_, r, 0.5 * o_.trail_step_m, o_.trail_s, false);
  else
    forget_before(marks_, t - o_.trail_s);

  const double w = o_.plot_s;
  s_q_.add(t, m.filter.q_hat, w);
  s_v_.add(t, m.filter.value, w);
  s_thr_.add(t, m.filter.threshold, w);
  s_mr_.add(t, std::min(m.robot.margin_solo, m.robot.margin_coupled), w);
  s_mh_.add(t, std::min(m.human.margin_solo, m.human.margin_coupled), w);
  s_hull_.add(t, m.robot.hull_distance, w);
  s_hs_.add(t, m.human_speed, w);
}

void LiveState::on_console_status(const s2c_lcm::console_status_t& m, int64_t now_us) {
  links_.record(comm::channel::kConsoleStatus, comm::Reject::none, now_us);
  last_us_ = now_us;
  status_ = m;
  has_status_ = true;
}

void LiveState::on_round_event(const s2c_lcm::round_event_t& m, int64_t now_us) {
  links_.record(comm::channel::kRoundEvent, comm::Reject::none, now_us);
  last_us_ = now_us;
  events_.push_back(m);
  while (events_.size() > o_.max_events) events_.pop_front();
  if (m.kind == s2c_lcm::round_event_t::FINISHED || m.kind == s2c_lcm::round_event_t::ABORTED)
    last_round_ = m.round_id;
}

void LiveState::on_bus_clients(const s2c_lcm::bus_clients_t& m, int64_t now_us) {
  bus_clients_[m.server + " " + m.listen] = {now_us, m};
}

std::vector<s2c_lcm::bus_clients_t> LiveState::bus_clients(int64_t now_us, int64_t max_age_us) const {
  std::vector<s2c_lcm::bus_clients_t> out;
  for (const auto& [key, r] : bus_clients_)
    if (now_us - r.first <= max_age_us) out.push_back(r.second);
  return out;
}

void LiveState::attach(comm::Bus& bus) {
  subs_.push_back(bus.subscribe<s2c_lcm::trial_state_t>(
      comm::channel::kTrialState, [this](const s2c_lcm::trial_state_t& m, const comm::MessageInfo&) {
        on_trial_state(m, comm::Bus::monotonic_us());
      }));
  subs_.push_back(bus.subscribe<s2c_lcm::console_status_t>(
      comm::channel::kConsoleStatus,
      [this](const s2c_lcm::console_status_t& m, const comm::MessageInfo&) {
        on_console_status(m, comm::Bus::monotonic_us());
      }));
  subs_.push_back(bus.subscribe<s2c_lcm::round_event_t>(
      comm::channel::kRoundEvent, [this](const s2c_lcm::round_event_t& m, const comm::MessageInfo&) {
        on_round_event(m, comm::Bus::monotonic_us());
      }));
  subs_.push_back(bus.subscribe<s2c_lcm::bus_clients_t>(
      comm::channel::kBusClients, [this](const s2c_lcm::bus_clients_t& m, const comm::MessageInfo&) {
        on_bus_clients(m, comm::Bus::monotonic_us());
      }));
}

void LiveState::detach(comm::Bus& bus) {
  for (auto id : subs_) bus.unsubscribe(id);
  subs_.clear();
}

}  // namespace s2c::ui
