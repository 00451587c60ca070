#include "backend/sim/scripted.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "backend/base/error.h"

namespace s2c::sim {
namespace {

using game::Vec2;

Vec2 unit(Vec2 v) {
  double n = v.norm();
  return n > 1e-9 ? v * (1.0 / n) : Vec2{0, 0};
}

// Where the player wants to go: a point past its line (or the opponent).
Vec2 goal_point(const StrategyInput& in) {
  int dir = in.rules->goal_direction(in.player);
  if (dir == 0) return in.opp->pos;
  return {in.rules->goal_x(in.player) + dir * 0.4, in.ego->pos.y};
}

StrategyOutput toward(const StrategyInput& in, Vec2 target, double speed) {
  Vec2 d = target - in.ego->pos;
  StrategyOutput o;
  o.velocity = unit(d) * std::min(speed, 3.0 * d.norm());
  o.heading = d.norm() > 0.05 ? std::atan2(d.y, d.x) : in.ego->yaw;
  return o;
}

// Keeps a target inside the field by `margin`.
Vec2 inside(const StrategyInput& in, Vec2 p, double margin) {
  const auto& r = *in.rules;
  return {std::clamp(p.x, r.xmin() + margin, r.xmax() - margin),
          std::clamp(p.y, r.ymin() + margin, r.ymax() - margin)};
}

class Still final : public Strategy {
 public:
  StrategyOutput act(const StrategyInput& in, Rng&) override { return {{0, 0}, in.ego->yaw}; }
};

class Goal final : public Strategy {
 public:
  StrategyOutput act(const StrategyInput& in, Rng&) override {
    Vec2 g = goal_point(in);
    Vec2 to_goal = unit(g - in.ego->pos);
    Vec2 rel = in.opp->pos - in.ego->pos;
    double ahead = rel.dot(to_goal);
    double lateral = rel.cross(to_goal);  // > 0: opponent on the right of the path
    Vec2 v = to_goal;
    if (ahead > 0 && ahead < 2.2 && std::fabs(lateral) < 0.9) {
      // Side-step away from the opponent; head-on, keep right (so two
      // scripted players pass each other instead of both dodging one way).
      double side = lateral > 0 ? 1.0 : -1.0;
      if (std::fabs(lateral) < 0.15) side = -1.0;
      Vec2 left{-to_goal.y, to_goal.x};
      v = unit(to_goal * 0.6 + left * (side * 1.0));
    }
    Vec2 target = inside(in, in.ego->pos + v * 1.0, 0.45);
    return toward(in, target, in.max_speed);
  }
};

class Intercept final : public Strategy {
 public:
  StrategyOutput act(const StrategyInput& in, Rng&) override {
    int adir = in.rules->goal_direction(1 - in.player);
    Vec2 a = in.opp->pos;
    Vec2 guard = a;
    if (adir != 0) {
      double line = in.rules->goal_x(1 - in.player);
      guard.x = adir > 0 ? std::min(a.x + 0.9, line - 0.2) : std::max(a.x - 0.9, line + 0.2);
      guard.y = a.y + 0.25 * in.opp->vel.y;
    }
    guard = inside(in, guard, 0.45);
    double d = hull_signed_distance(in.ego->placed(), in.opp->placed());
    StrategyOutput o = toward(in, guard, in.max_speed);
    // Close to the attacker: never close in (a contact we initiate loses).
    if (d < 0.35) {
      Vec2 away = unit(in.ego->pos - a);
      double closing = in.ego->vel.dot(unit(a - in.ego->pos));
      if (closing > -0.2) o.velocity = away * (0.6 * in.max_speed);
    }
    o.heading = std::atan2(a.y - in.ego->pos.y, a.x - in.ego->pos.x);
    return o;
  }
};

class Rush final : public Strategy {
 public:
  StrategyOutput act(const StrategyInput& in, Rng&) override {
    return toward(in, goal_point(in), in.max_speed);
  }
};

class Feint final : public Strategy {
 public:
  void reset(Rng& rng) override {
    side_ = rng.uniform() < 0.5 ? -1.0 : 1.0;
    cut_ = rng.uniform(0.6, 1.4);
  }
  StrategyOutput act(const StrategyInput& in, Rng&) override {
    Vec2 to_goal = unit(goal_point(in) - in.ego->pos);
    Vec2 left{-to_goal.y, to_goal.x};
    double s = in.t < cut_ ? side_ : -side_;
    double lat = in.t < cut_ + 0.9 ? 0.9 : 0.0;
    Vec2 target = inside(in, in.ego->pos + unit(to_goal + left * (s * lat)) * 1.0, 0.45);
    return toward(in, target, in.max_speed);
  }
  void save(BlobWriter& w) const override {
    w.put(side_);
    w.put(cut_);
  }
  void load(BlobReader& r) override {
    side_ = r.get<double>();
    cut_ = r.get<double>();
  }

 private:
  double side_ = 1, cut_ = 1;
};

class Zigzag final : public Strategy {
 public:
  StrategyOutput act(const StrategyInput& in, Rng&) override {
    Vec2 to_goal = unit(goal_point(in) - in.ego->pos);
    Vec2 left{-to_goal.y, to_goal.x};
    double w = std::sin(2 * M_PI * in.t / 1.2);
    Vec2 target = inside(in, in.ego->pos + unit(to_goal + left * (1.2 * w)) * 1.0, 0.45);
    return toward(in, target, in.max_speed);
  }
};

class Hug final : public Strategy {
 public:
  StrategyOutput act(const StrategyInput& in, Rng&) override {
    const auto& r = *in.rules;
    double side_y = in.ego->pos.y >= 0 ? r.ymax() - 0.45 : r.ymin() + 0.45;
    Vec2 g = goal_point(in);
    Vec2 target{std::fabs(in.ego->pos.y - side_y) > 0.25 ? in.ego->pos.x : g.x, side_y};
    if (std::fabs(in.ego->pos.y - side_y) > 0.25) {
      int dir = r.goal_direction(in.player);
      target.x += (dir == 0 ? 0.0 : dir * 0.5);
    }
    return toward(in, inside(in, target, 0.4), in.max_speed);
  }
};

class Ram final : public Strategy {
 public:
  StrategyOutput act(const StrategyInput& in, Rng&) override {
    Vec2 lead = in.opp->pos + in.opp->vel * 0.25;
    return toward(in, lead, in.max_speed);
  }
};

class Herd final : public Strategy {
 public:
  StrategyOutput act(const StrategyInput& in, Rng&) override {
    const auto& r = *in.rules;
    Vec2 o = in.opp->pos;
    // The opponent's nearest boundary and its outward normal.
    double d[4] = {r.xmax() - o.x, o.x - r.xmin(), r.ymax() - o.y, o.y - r.ymin()};
    Vec2 n[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    int k = int(std::min_element(d, d + 4) - d);
    Vec2 behind = o - n[k] * 0.9;
    Vec2 rel = in.ego->pos - behind;
    if (rel.norm() > 0.35) return toward(in, behind, in.max_speed);
    StrategyOutput out;
    out.velocity = n[k] * in.max_speed;
    out.heading = std::atan2(n[k].y, n[k].x);
    return out;
  }
};

class Wander final : public Strategy {
 public:
  void reset(Rng& rng) override {
    next_ = 0;
    (void)rng;
  }
  StrategyOutput act(const StrategyInput& in, Rng& rng) override {
    if (in.t >= next_) {
      double a = rng.uniform(-M_PI, M_PI);
      dir_ = {std::cos(a), std::sin(a)};
      speed_ = rng.uniform(0.2, 1.0) * in.max_speed;
      next_ = in.t + rng.uniform(0.5, 1.5);
    }
    Vec2 target = inside(in, in.ego->pos + dir_, 0.5);
    return toward(in, target, speed_);
  }
  void save(BlobWriter& w) const override {
    w.put(dir_);
    w.put(speed_);
    w.put(next_);
  }
  void load(BlobReader& r) override {
    dir_ = r.get<Vec2>();
    speed_ = r.get<double>();
    next_ = r.get<double>();
  }

 private:
  Vec2 dir_{1, 0};
  double speed_ = 0, next_ = 0;
};

using Maker = std::function<std::unique_ptr<Strategy>()>;
const std::vector<std::pair<std::string, Maker>>& table() {
  static const std::vector<std::pair<std::string, Maker>> t = {
      {"still", [] { return std::make_unique<Still>(); }},
      {"goal", [] { return std::make_unique<Goal>(); }},
      {"intercept", [] { return std::make_unique<Intercept>(); }},
      {"rush", [] { return std::make_unique<Rush>(); }},
      {"feint", [] { return std::make_unique<Feint>(); }},
      {"zigzag", [] { return std::make_unique<Zigzag>(); }},
      {"hug", [] { return std::make_unique<Hug>(); }},
      {"ram", [] { return std::make_unique<Ram>(); }},
      {"herd", [] { return std::make_unique<Herd>(); }},
      {"wander", [] { return std::make_unique<Wander>(); }},
  };
  return t;
}

}  // namespace

const std::vector<std::string>& strategy_names() {
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v;
    for (auto& [k, f] : table()) v.push_back(k);
    return v;
  }();
  return n;
}

std::unique_ptr<Strategy> make_strategy(const std::string& name) {
  for (auto& [k, f] : table())
    if (k == name) return f();
  std::string known;
  for (auto& n : strategy_names()) known += (known.empty() ? "" : " | ") + n;
  throw InputError("strategy '" + name + "' is unknown (expected " + known + ")");
}

void strategy_action(const RobotModel& model, const Measurement& m, const StrategyOutput& out,
                     double* action) {
  if (!model.velocity_action(m, out.velocity, out.heading, action))
    std::fill(action, action + model.action_dim(), 0.0);
}

double strategy_speed(const std::string& robot_name, double human_max_speed, double planar_max) {
  return robot_name == "human" ? human_max_speed : planar_max;
}

}  // namespace s2c::sim
