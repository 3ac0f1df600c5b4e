#include "devices/sim/sim_head.h"

#include <gtest/gtest.h>

namespace saccade::sim {
namespace {

HeadModel Model() { return HeadModel::FromUrdfFile(DefaultHeadDirectory() + "/head.urdf"); }

TEST(SimHead, MoveTakesTheTimeTheVelocityLimitsImply) {
  SimHead head(Model(), JointState{});
  JointState target{};
  target[Index(JointId::kNeckYaw)] = 0.6;     // 1.2 rad/s
  target[Index(JointId::kLeftEyePan)] = 0.4;  // 4 rad/s
  const HeadMoveResult r = head.MoveTo(target);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_GE(r.duration_s, 0.6 / 1.2);
  EXPECT_LT(r.duration_s, 0.6 / 1.2 + 0.2);  // plus the acceleration ramp
  EXPECT_EQ(head.State(), target);
  // The speed along the move never exceeds any joint's velocity limit.
  const auto& limits = head.Limits();
  const double dt = 1e-3;
  for (double t = 0; t < r.duration_s; t += dt) {
    const JointState a = head.StateDuringMove(JointState{}, target, t),
                     b = head.StateDuringMove(JointState{}, target, t + dt);
    for (size_t i = 0; i < a.size(); ++i) EXPECT_LE(std::abs(b[i] - a[i]) / dt, limits[i].velocity * 1.001) << i;
  }
  EXPECT_EQ(head.StateDuringMove(JointState{}, target, r.duration_s), target);
}

TEST(SimHead, RefusesTargetsOutsideTheLimits) {
  SimHead head(Model(), JointState{});
  JointState target{};
  target[Index(JointId::kNeckPitch)] = 1.0;
  const HeadMoveResult r = head.MoveTo(target);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("neck_pitch"), std::string::npos) << r.error;
  EXPECT_EQ(head.State(), JointState{});  // did not move
}

TEST(SimHead, SmallEyeSaccadeIsFasterThanANeckTurn) {
  SimHead head(Model(), JointState{});
  JointState eyes{}, neck{};
  eyes[Index(JointId::kLeftEyePan)] = eyes[Index(JointId::kRightEyePan)] = 0.2;
  neck[Index(JointId::kNeckYaw)] = 0.2;
  EXPECT_LT(head.MoveDuration(JointState{}, eyes), head.MoveDuration(JointState{}, neck));
}

}  // namespace
}  // namespace saccade::sim
