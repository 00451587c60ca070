// The go2 leg kinematics and the trot gait (robots/go2/gait.h) against the
// compiled MuJoCo model and against themselves.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "backend/sim/robots/go2/action_law.h"
#include "backend/sim/robots/go2/gait.h"
#include "tests/sim/sim_fixtures.h"

using namespace s2c;
using namespace s2c::sim;

namespace {
// A pose inside every joint's range, away from the knee's limits.
gait::Leg3 random_leg(std::mt19937& g) {
  std::uniform_real_distribution<double> hip(-0.5, 0.5), thigh(-0.3, 1.8), knee(-2.5, -0.9);
  return {hip(g), thigh(g), knee(g)};
}
}  // namespace

TEST(Gait, ForwardKinematicsMatchesTheCompiledModel) {
  auto w = test::world("go2", "go2");
  const mjModel* m = w->model();
  mjData* d = mj_makeData(m);
  std::mt19937 g(3);
  const auto& names = go2_joint_names();
  const char* legs[4] = {"FL", "FR", "RL", "RR"};
  const int trunk = mj_name2id(m, mjOBJ_BODY, "p0_trunk");
  for (int trial = 0; trial < 20; ++trial) {
    mj_resetData(m, d);
    std::array<gait::Leg3, 4> q;
    for (int l = 0; l < 4; ++l) {
      q[size_t(l)] = random_leg(g);
      for (int k = 0; k < 3; ++k) {
        int j = mj_name2id(m, mjOBJ_JOINT, ("p0_" + std::string(names[size_t(3 * l + k)])).c_str());
        d->qpos[m->jnt_qposadr[j]] = q[size_t(l)][size_t(k)];
      }
    }
    mj_kinematics(m, d);
    const double* tp = d->xpos + 3 * trunk;
    const double* R = d->xmat + 9 * trunk;
    for (int l = 0; l < 4; ++l) {
      int foot = mj_name2id(m, mjOBJ_GEOM, ("p0_" + std::string(legs[l]) + "_foot").c_str());
      const double* fp = d->geom_xpos + 3 * foot;
      double rel[3] = {fp[0] - tp[0], fp[1] - tp[1], fp[2] - tp[2]}, body[3];
      mju_mulMatTVec(body, R, rel, 3, 3);  // world -> trunk frame
      gait::Vec3 f = gait::foot_position(l, q[size_t(l)]);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[size_t(k)], body[k], 1e-9) << "leg " << l;
    }
  }
  mj_deleteData(d);
}

TEST(Gait, InverseKinematicsInvertsForwardKinematics) {
  std::mt19937 g(7);
  for (int trial = 0; trial < 500; ++trial) {
    const int l = trial % 4;
    const gait::Leg3 q = random_leg(g);
    const gait::Leg3 back = gait::leg_ik(l, gait::foot_position(l, q));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[size_t(k)], q[size_t(k)], 1e-7) << "leg " << l;
  }
}

TEST(Gait, UnreachableTargetsLandOnTheWorkspaceBoundary) {
  // 1 m below the hip: the leg stretches straight down (knee nearly straight).
  const gait::Vec3 far = {gait::kHipX, gait::kHipY + gait::kThighOffset, -1.0};
  const gait::Leg3 q = gait::leg_ik(0, far);
  EXPECT_LT(q[2], 0.0);
  EXPECT_GT(q[2], -0.2);
  const gait::Vec3 f = gait::foot_position(0, q);
  EXPECT_NEAR(f[2], -(gait::kThigh + gait::kCalf), 0.01);
}

TEST(Gait, StanceFeetMoveAtTheCommandedVelocityAndSwingFeetLift) {
  gait::TrotParams p;
  const gait::Vec3 cmd = {0.4, -0.2, 0.5};
  gait::GaitFeedback measured;
  measured.velocity = cmd;
  const double dclock = 1e-4, dt = dclock * p.period_s;
  int stance = 0, swing = 0;
  for (double clock = 0.01; clock < 1.0; clock += 0.05) {
    auto a = gait::foot_targets(p, clock, cmd, measured);
    auto b = gait::foot_targets(p, clock + dclock, cmd, measured);
    for (int l = 0; l < 4; ++l) {
      const double s = gait::leg_phase(l, clock);
      const gait::Vec3 n = gait::nominal_foot(l, p);
      if (s > 0.01 && s < p.duty - 0.01) {
        ++stance;
        // Ground-fixed foot: moves at -(v + w x r) in the trunk frame.
        EXPECT_NEAR((b[size_t(l)][0] - a[size_t(l)][0]) / dt, -(cmd[0] - cmd[2] * n[1]), 1e-6);
        EXPECT_NEAR((b[size_t(l)][1] - a[size_t(l)][1]) / dt, -(cmd[1] + cmd[2] * n[0]), 1e-6);
        EXPECT_DOUBLE_EQ(a[size_t(l)][2], p.foot_height);
      } else if (s > p.duty + 0.05 && s < 0.95) {
        ++swing;
        EXPECT_GT(a[size_t(l)][2], p.foot_height + 0.01);
      }
    }
  }
  EXPECT_GT(stance, 20);
  EXPECT_GT(swing, 20);
  // Diagonal pairs share a phase, the pairs are half a cycle apart.
  EXPECT_DOUBLE_EQ(gait::leg_phase(0, 0.3), gait::leg_phase(3, 0.3));
  EXPECT_DOUBLE_EQ(gait::leg_phase(1, 0.3), gait::leg_phase(2, 0.3));
  EXPECT_NEAR(gait::leg_phase(1, 0.3), 0.8, 1e-12);
}

TEST(Gait, StridesAreBoundedByTheReach) {
  gait::TrotParams p;
  const gait::Vec3 cmd = {20.0, 0, 0};  // absurd: clipped to max_reach either side
  gait::GaitFeedback fb;
  fb.velocity = cmd;
  auto first = gait::foot_targets(p, 0.0, cmd, fb);
  const gait::Vec3 n = gait::nominal_foot(0, p);
  EXPECT_NEAR(first[0][0] - n[0], p.max_reach, 1e-12);
}
