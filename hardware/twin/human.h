// The twin's own human strategies, beside the scripted ones of sim/scripted.h:
//
//   play  (the default twin.human_strategy) plays the game in either role:
//         with a touchdown line (symmetric game, asymmetric attacker) it runs
//         `goal` (to the line, side-stepping the robot); without one (the
//         asymmetric defender) it runs `mark` below.
//   mark  zone defence: waits a little before the own line and gives ground
//         only to stay `standoff` ahead of the attacker, follows the
//         attacker's sideways moves with a human's reaction lag (so a quick
//         side-step can beat it), and never closes in:
//         within `clear` of the robot's hull it stands its ground (no
//         velocity toward the robot, a slight give), so a contact is the
//         robot's (a contact's initiator is at fault).
//
// A human who charges the robot (`rush` or `ram` as the defender) loses every
// round by a contact fault within a second; `play` is what a newcomer's first
// console session should show.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "backend/sim/scripted.h"

namespace s2c::twin {

struct MarkParams {
  double standoff = 1.2;   // distance kept ahead of the attacker, toward its line (m)
  double home = 0.9;       // waits this far before the attacker's line (m)
  double lag_s = 0.25;     // reaction lag when following the attacker's y (s)
  double lead_s = 0.3;     // anticipation of the attacker's lateral velocity (s)
  double clear = 0.35;     // hull distance under which the defender never closes in (m)
  double margin = 0.45;    // targets stay this far inside the field (m)
  double wall = 0.35;      // within this of a boundary, never move outward (m)
};

class Mark final : public sim::Strategy {
 public:
  explicit Mark(const MarkParams& p = {}) : p_(p) {}
  sim::StrategyOutput act(const sim::StrategyInput& in, Rng& rng) override;
  void reset(Rng&) override { t_prev_ = -1; }
  void save(BlobWriter& w) const override;
  void load(BlobReader& r) override;

 private:
  MarkParams p_;
  double y_ = 0, t_prev_ = -1;
};

// `goal` with a line, `mark` without one, decided at every step from the rules.
class Play final : public sim::Strategy {
 public:
  Play();
  sim::StrategyOutput act(const sim::StrategyInput& in, Rng& rng) override;
  void reset(Rng& rng) override;
  void save(BlobWriter& w) const override;
  void load(BlobReader& r) override;

 private:
  std::unique_ptr<sim::Strategy> goal_;
  Mark mark_;
};

// The names twin.human_strategy accepts: the twin's own, then sim::strategy_names().
const std::vector<std::string>& human_strategy_names();
// Throws InputError for an unknown name.
std::unique_ptr<sim::Strategy> make_human_strategy(const std::string& name);

}  // namespace s2c::twin
