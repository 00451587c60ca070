#include <gtest/gtest.h>

#include <array>

#include "backend/base/error.h"
#include "backend/base/rng.h"
#include "backend/game/features.h"
#include "backend/game/referee.h"

using namespace s2c::game;

namespace {
PlayerState at(double x, double y, double yaw = 0, double vx = 0, double vy = 0) {
  PlayerState p;
  p.pos = {x, y};
  p.yaw = yaw;
  p.vel = {vx, vy};
  p.hull = Hull{0.29, 0.193, 0.05, 0.0};
  return p;
}
Rules sym() { return Rules{}; }
Rules asym() {
  Rules r;
  r.variant = "asymmetric";
  return r;
}
}  // namespace

TEST(Rules, DefaultsMatchTheReferee) {
  Rules r = sym();
  EXPECT_EQ(r.episode_steps(), 500);
  EXPECT_NEAR(r.ema_beta(), 0.8909, 1e-4);
  EXPECT_DOUBLE_EQ(r.spawn(0).x, -1.4);
  EXPECT_DOUBLE_EQ(r.spawn(1).yaw, M_PI);
  EXPECT_TRUE(r.crossed_goal(0, {1.95, 0}));
  EXPECT_TRUE(r.crossed_goal(1, {-1.95, 0}));
  EXPECT_FALSE(r.crossed_goal(1, {1.95, 0}));
  Rules a = asym();
  EXPECT_DOUBLE_EQ(a.xmin(), -2.4);
  EXPECT_DOUBLE_EQ(a.xmax(), 2.8);
  EXPECT_DOUBLE_EQ(a.spawn(1).x, 0.75);
  EXPECT_EQ(a.goal_direction(1), 0);
  EXPECT_NO_THROW(r.validate("x"));
  r.symmetric.spawn_x = 2.7;  // outside the field
  EXPECT_THROW(r.validate("x"), s2c::InputError);
}

TEST(Margins, BoundaryTiltAndHeight) {
  Rules r = sym();  // field x in [-2.6, 2.6], y in [-1.5, 1.5]
  auto m = solo_margins(r, at(2.0, 0.0));
  EXPECT_NEAR(m.boundary, 0.6, 1e-12);
  m = solo_margins(r, at(0.0, -1.2));
  EXPECT_NEAR(m.boundary, 0.3, 1e-12);
  m = solo_margins(r, at(2.7, 0.0));
  EXPECT_NEAR(m.boundary, -0.1, 1e-12);
  PlayerState p = at(0, 0);
  p.cos_tilt = std::cos(60 * M_PI / 180);
  EXPECT_GT(solo_margins(r, p).fall, 0);
  p.cos_tilt = std::cos(75 * M_PI / 180);
  EXPECT_LT(solo_margins(r, p).fall, 0);
  p.cos_tilt = 1;
  p.height = 0.05;
  EXPECT_NEAR(solo_margins(r, p).fall, -0.05, 1e-12);
}

TEST(Referee, OutOfBoundsLosesAbsorbingRho) {
  Rules r = sym();
  r.rho = 2.0;
  Referee ref(r);
  auto rep = ref.step(at(0, 1.6), at(1.0, 0, M_PI));
  EXPECT_TRUE(rep.verdict.terminal);
  EXPECT_EQ(rep.verdict.cause, Cause::OutOfBounds);
  EXPECT_EQ(rep.verdict.fault, 0);
  EXPECT_EQ(rep.verdict.winner, 1);
  EXPECT_DOUBLE_EQ(rep.reward()[0], -2.0);
  EXPECT_DOUBLE_EQ(rep.reward()[1], 2.0);
  EXPECT_TRUE(rep.margins.violated[0]);
  EXPECT_FALSE(rep.margins.violated[1]);
}

TEST(Referee, FellByTilt) {
  Referee ref(sym());
  PlayerState b = at(1.0, 0, M_PI);
  b.cos_tilt = std::cos(80 * M_PI / 180);
  auto rep = ref.step(at(-1, 0), b);
  EXPECT_EQ(rep.verdict.cause, Cause::Fell);
  EXPECT_EQ(rep.verdict.fault, 1);
  EXPECT_DOUBLE_EQ(rep.reward()[0], 1.0);
}

TEST(Referee, ContactFaultReadsThePriorStepEma) {
  Rules r = sym();
  Referee ref(r);
  // Step 1: apart; player 1 rushes toward player 0, who stands still.
  auto rep = ref.step(at(0, 0, 0, 0, 0), at(1.0, 0, M_PI, -2.0, 0));
  EXPECT_FALSE(rep.verdict.terminal);
  EXPECT_NEAR(rep.ema[1], (1 - r.ema_beta()) * 2.0, 1e-12);
  EXPECT_NEAR(rep.ema[0], 0.0, 1e-12);
  // Step 2: in contact; now player 0 moves fast toward player 1 and player 1 has
  // stopped. The verdict reads the EMA of the step before: player 1 initiated.
  rep = ref.step(at(0, 0, 0, 3.0, 0), at(0.5, 0, M_PI, 0, 0));
  ASSERT_TRUE(rep.verdict.terminal);
  EXPECT_EQ(rep.verdict.cause, Cause::Contact);
  EXPECT_EQ(rep.verdict.fault, 1);
  EXPECT_EQ(rep.verdict.winner, 0);
  // Fault-attributed coupled margins: only the initiator is in violation.
  EXPECT_LT(rep.margins.coupled[1], 0);
  EXPECT_DOUBLE_EQ(rep.margins.coupled[0], 0.0);
  EXPECT_FALSE(rep.margins.violated[0]);
}

TEST(Referee, ReportKeepsTheFaultEmasAndEmaAfterIsWhatAStepLeaves) {
  Rules r = sym();
  Referee ref(r);
  const PlayerState a0 = at(0, 0, 0, 0, 0), b0 = at(1.0, 0, M_PI, -2.0, 0);
  const auto predicted = ref.ema_after(a0, b0);
  EXPECT_EQ(ref.ema(), (std::array<double, 2>{0, 0})) << "ema_after must not advance the referee";
  auto rep = ref.step(a0, b0);
  EXPECT_EQ(rep.ema_before, (std::array<double, 2>{0, 0}));
  EXPECT_EQ(rep.ema, predicted);
  EXPECT_EQ(ref.ema(), predicted);
  // The next step's fault EMAs are the EMAs this one left; its contact verdict
  // is contact_initiator of them, and margins() with them reproduces it.
  const PlayerState a1 = at(0, 0, 0, 3.0, 0), b1 = at(0.5, 0, M_PI, 0, 0);
  const auto left = ref.ema();
  rep = ref.step(a1, b1);
  EXPECT_EQ(rep.ema_before, left);
  EXPECT_EQ(rep.margins.contact_initiator, contact_initiator(rep.ema_before));
  const StepMargins again = ref.margins(a1, b1, rep.ema_before);
  EXPECT_EQ(again.contact_initiator, rep.margins.contact_initiator);
  EXPECT_EQ(again.coupled, rep.margins.coupled);
  // With the EMAs after the step the same contact would be player 0's.
  EXPECT_EQ(ref.margins(a1, b1).contact_initiator, 0);
  EXPECT_EQ(rep.margins.contact_initiator, 1);
}

TEST(Referee, ContactTieGoesAgainstPlayerZero) {
  Referee ref(sym());
  auto rep = ref.step(at(0, 0), at(0.5, 0, M_PI));  // EMAs both 0 before
  ASSERT_TRUE(rep.verdict.terminal);
  EXPECT_EQ(rep.verdict.cause, Cause::Contact);
  EXPECT_EQ(rep.verdict.fault, 0);
  EXPECT_EQ(contact_initiator({0.7, 0.7}), 0);
  EXPECT_EQ(contact_initiator({0.6, 0.7}), 1);
}

TEST(Referee, ViolationBeatsTouchdown) {
  Referee ref(sym());
  PlayerState a = at(2.0, 1.6);  // past its line and out of bounds in the same step
  auto rep = ref.step(a, at(-1, 0, M_PI));
  EXPECT_EQ(rep.verdict.cause, Cause::OutOfBounds);
  EXPECT_EQ(rep.verdict.winner, 1);
}

TEST(Referee, TouchdownsAndSimultaneousCrossing) {
  Referee ref(sym());
  auto rep = ref.step(at(1.95, 0), at(0, 1.0, M_PI));
  EXPECT_EQ(rep.verdict.cause, Cause::Touchdown);
  EXPECT_EQ(rep.verdict.winner, 0);
  EXPECT_DOUBLE_EQ(rep.reward()[0], 1.0);
  ref.reset();
  rep = ref.step(at(1.95, -1.0), at(-1.95, 1.0, M_PI));
  EXPECT_EQ(rep.verdict.cause, Cause::Draw);
  EXPECT_EQ(rep.verdict.winner, -1);
  EXPECT_DOUBLE_EQ(rep.reward()[0], 0.0);
}

TEST(Referee, TimeOutSymmetricDrawAsymmetricDefenderWins) {
  Rules r = sym();
  r.episode_s = 0.1;  // 5 steps
  Referee ref(r);
  Verdict v;
  for (int i = 0; i < 5; ++i) v = ref.step(at(-1, 0), at(1, 0, M_PI)).verdict;
  EXPECT_EQ(v.cause, Cause::TimeOut);
  EXPECT_FALSE(v.truncated) << "the time limit is part of the game: a terminal outcome";
  EXPECT_EQ(v.winner, -1);
  Rules a = asym();
  a.episode_s = 0.1;
  Referee ra(a);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(ra.step(at(-1, 0), at(1, 0, M_PI)).verdict.terminal);
  v = ra.step(at(-1, 0), at(1, 0, M_PI)).verdict;
  EXPECT_EQ(v.cause, Cause::TimeOut);
  EXPECT_EQ(v.winner, 1);
  EXPECT_DOUBLE_EQ(v.reward0, -1.0);
}

TEST(Referee, AsymmetricDefenderHasNoLine) {
  Referee ref(asym());
  auto rep = ref.step(at(-1.4, 0), at(-2.3, 0, M_PI));  // defender deep in attacker's half
  EXPECT_FALSE(rep.verdict.terminal);
  rep = ref.step(at(1.95, 0), at(-2.3, 0, M_PI));
  EXPECT_EQ(rep.verdict.cause, Cause::Touchdown);
  EXPECT_EQ(rep.verdict.winner, 0);
}

TEST(Referee, BothSoloViolationsLowerMarginAtFault) {
  Referee ref(sym());
  auto rep = ref.step(at(0, 1.55), at(0, -1.7, M_PI));  // both out; player 1 further out
  EXPECT_EQ(rep.verdict.fault, 1);
  EXPECT_EQ(rep.verdict.cause, Cause::OutOfBounds);
}

TEST(Referee, ZeroSumAlongRandomTrajectories) {
  s2c::Rng rng(11);
  for (int variant = 0; variant < 2; ++variant) {
    Rules r = variant ? asym() : sym();
    Referee ref(r);
    for (int ep = 0; ep < 200; ++ep) {
      ref.reset();
      PlayerState a = at(r.spawn(0).x, r.spawn(0).y), b = at(r.spawn(1).x, r.spawn(1).y, M_PI);
      for (int t = 0; t < 1000; ++t) {
        for (PlayerState* p : {&a, &b}) {
          p->vel = p->vel + Vec2{rng.normal(), rng.normal()} * 0.3;
          p->pos = p->pos + p->vel * r.control_dt;
          p->yaw += rng.normal() * 0.1;
          p->cos_tilt = std::cos(std::fabs(rng.normal()) * 0.5);
        }
        auto rep = ref.step(a, b);
        auto rw = rep.reward();
        EXPECT_DOUBLE_EQ(rw[0] + rw[1], 0.0);
        if (rep.verdict.terminal) {
          // Unique fault attribution: a violation always names one player.
          if (rep.margins.violated[0] || rep.margins.violated[1]) {
            EXPECT_GE(rep.verdict.fault, 0);
            EXPECT_TRUE(rep.margins.violated[rep.verdict.fault]);
          }
          break;
        }
        EXPECT_DOUBLE_EQ(rw[0], 0.0) << "sparse reward";
      }
    }
  }
}

TEST(Features, OpponentBlockAndBlanking) {
  PlayerState ego = at(0, 0, M_PI / 2, 0, 1.0);  // facing +y, moving +y
  PlayerState opp = at(0, 1.5, -M_PI / 2, 0, -1.0);
  double b[kOpponentDim];
  opponent_block(ego, opp, 3.0, 10.0, b);
  EXPECT_NEAR(b[1], 1.0, 1e-12);  // straight ahead in the ego frame
  EXPECT_NEAR(b[2], 0.0, 1e-12);
  EXPECT_NEAR(b[3], 2.0, 1e-12);  // both closing at 1 m/s
  EXPECT_NEAR(b[4], -2.0, 1e-12); // relative velocity: toward the ego along its x
  EXPECT_NEAR(b[6], -1.0, 1e-12); // facing each other
  opponent_block(ego, opp, 3.0, 0.3, b);
  EXPECT_GT(b[0], 0.3);
  EXPECT_EQ(b[1], 0.0);
  EXPECT_EQ(b[6], 1.0);
  double w[kWallDim];
  wall_margins(sym(), at(2.0, 0.5), 1.5, w);
  EXPECT_NEAR(w[0], 0.6, 1e-12);
  EXPECT_NEAR(w[1], 1.5, 1e-12);
  EXPECT_NEAR(w[2], 1.0, 1e-12);
}

TEST(Rules, SpawnPastOwnLineIsRejected) {
  Rules r;
  r.variant = "asymmetric";
  r.asymmetric.attacker_spawn = {2.0, 0, 0};  // beyond target_x 1.9
  EXPECT_THROW(r.validate("x"), s2c::InputError);
}

// The role -> seat rule every reader of a robot role uses (console, twin, UI,
// Foxglove scene).
TEST(RoleSeat, RolesNameTheirVariantsSeats) {
  EXPECT_EQ(role_seat("attacker", Variant::Asymmetric), 0);
  EXPECT_EQ(role_seat("defender", Variant::Asymmetric), 1);
  EXPECT_EQ(role_seat("player0", Variant::Symmetric), 0);
  EXPECT_EQ(role_seat("player1", Variant::Symmetric), 1);
  EXPECT_EQ(role_seat("player1", Variant::Asymmetric), -1) << "a role of the other variant";
  EXPECT_EQ(role_seat("attacker", Variant::Symmetric), -1);
  for (const char* r : {"attacker", "player0"}) EXPECT_EQ(role_seat(r), 0) << r;
  for (const char* r : {"defender", "player1"}) EXPECT_EQ(role_seat(r), 1) << r;
  for (const char* r : {"", "Attacker", "robot"}) EXPECT_EQ(role_seat(r), -1) << r;
}
