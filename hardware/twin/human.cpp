#include "hardware/twin/human.h"

#include <algorithm>
#include <cmath>

#include "backend/base/error.h"
#include "backend/game/geometry.h"

namespace s2c::twin {
namespace {

using game::Vec2;

Vec2 unit(Vec2 v) {
  const double n = v.norm();
  return n > 1e-9 ? v * (1.0 / n) : Vec2{0, 0};
}

}  // namespace

sim::StrategyOutput Mark::act(const sim::StrategyInput& in, Rng& rng) {
  const game::Rules& r = *in.rules;
  const int att = 1 - in.player;
  const int dir = r.goal_direction(att);
  const Vec2 a = in.opp->pos, me = in.ego->pos;
  if (dir == 0) {  // the attacker has no line either: nothing to defend, stand
    (void)rng;
    return {{0, 0}, std::atan2(a.y - me.y, a.x - me.x)};
  }
  // The attacker's y as a human perceives it: a first-order lag, with a
  // little anticipation of its sideways velocity.
  const double y_seen = a.y + p_.lead_s * in.opp->vel.y;
  if (t_prev_ < 0 || in.t < t_prev_) {
    y_ = y_seen;
  } else {
    const double dt = in.t - t_prev_;
    y_ += (y_seen - y_) * std::min(1.0, dt / std::max(p_.lag_s, 1e-3));
  }
  t_prev_ = in.t;

  // x: wait in the zone `home` before the line, give ground only to keep
  // `standoff` ahead of the attacker, never further than just past the line.
  const double line = r.goal_x(att);
  Vec2 target{a.x + dir * p_.standoff, y_};
  target.x = dir > 0 ? std::clamp(target.x, line - p_.home, line + 0.3)
                     : std::clamp(target.x, line - 0.3, line + p_.home);
  target.x = std::clamp(target.x, r.xmin() + p_.margin, r.xmax() - p_.margin);
  target.y = std::clamp(target.y, r.ymin() + p_.margin, r.ymax() - p_.margin);

  const Vec2 d = target - me;
  Vec2 v = unit(d) * std::min(in.max_speed, 3.0 * d.norm());
  // Close to the robot: drop every velocity component toward it and back off,
  // so the defender's closing speed is negative (a contact is the robot's).
  const double gap = game::hull_signed_distance(in.ego->placed(), in.opp->placed());
  if (gap < p_.clear) {
    const Vec2 u = unit(a - me);
    const double toward = v.dot(u);
    if (toward > 0) v = v - u * toward;
    // Stand the ground, giving only a little: a contact the robot runs into
    // is the robot's fault.
    const double back = std::clamp((p_.clear - gap) / p_.clear, 0.0, 1.0) * 0.25 * in.max_speed;
    v = v - u * back;
    // Cornered (backing off would leave the field): step aside instead,
    // toward the middle of the field.
    const Vec2 side{-u.y, u.x};
    const double to_mid = side.dot(Vec2{0.5 * (r.xmin() + r.xmax()), 0.5 * (r.ymin() + r.ymax())} - me);
    const Vec2 aside = side * (to_mid >= 0 ? 1.0 : -1.0);
    const Vec2 ahead = me + v * 0.3;
    if (ahead.x < r.xmin() + p_.wall || ahead.x > r.xmax() - p_.wall || ahead.y < r.ymin() + p_.wall ||
        ahead.y > r.ymax() - p_.wall)
      v = v + aside * (0.8 * in.max_speed);
    const double n = v.norm();
    if (n > in.max_speed) v = v * (in.max_speed / n);
  }
  // Never run out of the field: no velocity outward within `wall` of a boundary.
  if ((me.x < r.xmin() + p_.wall && v.x < 0) || (me.x > r.xmax() - p_.wall && v.x > 0)) v.x = 0;
  if ((me.y < r.ymin() + p_.wall && v.y < 0) || (me.y > r.ymax() - p_.wall && v.y > 0)) v.y = 0;
  sim::StrategyOutput o;
  o.velocity = v;
  o.heading = std::atan2(a.y - me.y, a.x - me.x);
  return o;
}

void Mark::save(BlobWriter& w) const {
  w.put(y_);
  w.put(t_prev_);
}

void Mark::load(BlobReader& r) {
  y_ = r.get<double>();
  t_prev_ = r.get<double>();
}

Play::Play() : goal_(sim::make_strategy("goal")) {}

sim::StrategyOutput Play::act(const sim::StrategyInput& in, Rng& rng) {
  if (in.rules->goal_direction(in.player) != 0) return goal_->act(in, rng);
  return mark_.act(in, rng);
}

void Play::reset(Rng& rng) {
  goal_->reset(rng);
  mark_.reset(rng);
}

void Play::save(BlobWriter& w) const {
  goal_->save(w);
  mark_.save(w);
}

void Play::load(BlobReader& r) {
  goal_->load(r);
  mark_.load(r);
}

const std::vector<std::string>& human_strategy_names() {
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v = {"play", "mark"};
    for (const auto& s : sim::strategy_names()) v.push_back(s);
    return v;
  }();
  return n;
}

std::unique_ptr<sim::Strategy> make_human_strategy(const std::string& name) {
  if (name == "play") return std::make_unique<Play>();
  if (name == "mark") return std::make_unique<Mark>();
  for (const auto& s : sim::strategy_names())
    if (s == name) return sim::make_strategy(name);
  std::string known;
  for (const auto& s : human_strategy_names()) known += (known.empty() ? "" : " | ") + s;
  throw InputError("twin.human_strategy '" + name + "' is unknown (expected " + known + ")");
}

}  // namespace s2c::twin
