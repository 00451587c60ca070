#include "backend/game/referee.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace s2c::game {

const char* cause_name(Cause c) {
  switch (c) {
    case Cause::None: return "none";
    case Cause::Touchdown: return "touchdown";
    case Cause::Contact: return "contact";
    case Cause::Fell: return "fell";
    case Cause::OutOfBounds: return "out_of_bounds";
    case Cause::TimeOut: return "time_out";
    case Cause::Draw: return "draw";
  }
  return "?";
}

SoloMargins solo_margins(const Rules& r, const PlayerState& p) {
  SoloMargins m;
  m.boundary = rect_inside_distance(p.pos, r.xmin(), r.xmax(), r.ymin(), r.ymax());
  if (!p.can_fall) {
    m.fall = std::numeric_limits<double>::infinity();
    return m;
  }
  double tilt = p.cos_tilt - std::cos(r.max_tilt_deg * M_PI / 180.0);
  double height = p.height - r.min_height;
  m.fall = std::min(tilt, height);
  return m;
}

double closing_speed(const PlayerState& self, const PlayerState& other) {
  Vec2 d = other.pos - self.pos;
  double n = d.norm();
  if (n < 1e-9) return 0.0;
  return self.vel.dot(d * (1.0 / n));
}

int contact_initiator(const std::array<double, 2>& ema_before) {
  return ema_before[0] >= ema_before[1] ? 0 : 1;
}

double coupled_margin(double hull_distance, int player, int initiator) {
  if (hull_distance >= 0 || initiator < 0) return hull_distance;
  return player == initiator ? hull_distance : 0.0;
}

static Cause solo_cause(const SoloMargins& s) {
  return s.boundary < s.fall ? Cause::OutOfBounds : Cause::Fell;
}

Verdict adjudicate(const Rules& r, const StepMargins& m, const std::array<bool, 2>& crossed,
                   bool time_up) {
  Verdict v;
  const bool f0 = m.violated[0], f1 = m.violated[1];
  if (f0 || f1) {
    int fault;
    if (f0 && f1) {
      if (m.contact_initiator >= 0)
        fault = m.contact_initiator;
      else
        fault = m.total[0] <= m.total[1] ? 0 : 1;
    } else {
      fault = f0 ? 0 : 1;
    }
    v.terminal = true;
    v.fault = fault;
    v.winner = 1 - fault;
    bool by_contact = m.contact_initiator == fault && m.coupled[fault] < m.solo[fault].solo();
    v.cause = by_contact ? Cause::Contact : solo_cause(m.solo[fault]);
    v.reward0 = fault == 1 ? r.rho : -r.rho;
    return v;
  }
  if (crossed[0] || crossed[1]) {
    v.terminal = true;
    if (crossed[0] && crossed[1]) {
      v.cause = Cause::Draw;
      v.winner = -1;
      v.reward0 = 0;
    } else {
      v.cause = Cause::Touchdown;
      v.winner = crossed[0] ? 0 : 1;
      v.reward0 = crossed[0] ? r.touchdown_reward : -r.touchdown_reward;
    }
    return v;
  }
  if (time_up) {
    v.terminal = true;
    v.cause = Cause::TimeOut;
    if (r.kind() == Variant::Asymmetric) {
      v.winner = 1;  // the defender holds
      v.reward0 = -r.touchdown_reward;
    } else {
      v.winner = -1;
      v.reward0 = 0;
    }
  }
  return v;
}

StepMargins Referee::margins(const PlayerState& p0, const PlayerState& p1) const {
  return margins(p0, p1, ema_);
}

StepMargins Referee::margins(const PlayerState& p0, const PlayerState& p1,
                             const std::array<double, 2>& ema_before) const {
  StepMargins m;
  m.solo = {solo_margins(rules_, p0), solo_margins(rules_, p1)};
  m.hull_distance = hull_signed_distance(p0.placed(), p1.placed());
  m.contact_initiator = m.hull_distance < 0 ? contact_initiator(ema_before) : -1;
  for (int i = 0; i < 2; ++i) {
    m.coupled[i] = coupled_margin(m.hull_distance, i, m.contact_initiator);
    m.total[i] = std::min(m.solo[i].solo(), m.coupled[i]);
    m.violated[i] = m.total[i] < 0;
  }
  return m;
}

std::array<double, 2> Referee::ema_after(const PlayerState& p0, const PlayerState& p1) const {
  const std::array<double, 2> closing = {closing_speed(p0, p1), closing_speed(p1, p0)};
  return {beta_ * ema_[0] + (1.0 - beta_) * closing[0], beta_ * ema_[1] + (1.0 - beta_) * closing[1]};
}

StepReport Referee::step(const PlayerState& p0, const PlayerState& p1) {
  StepReport rep;
  rep.ema_before = ema_;
  rep.margins = margins(p0, p1, rep.ema_before);  // contact fault reads the EMAs of the step before
  ++steps_;
  std::array<bool, 2> crossed = {rules_.crossed_goal(0, p0.pos), rules_.crossed_goal(1, p1.pos)};
  rep.verdict = adjudicate(rules_, rep.margins, crossed, steps_ >= rules_.episode_steps());
  rep.closing = {closing_speed(p0, p1), closing_speed(p1, p0)};
  ema_ = ema_after(p0, p1);
  rep.ema = ema_;
  return rep;
}

}  // namespace s2c::game
