// The saccade step over the ports, with stand-in devices: it moves the head to the solved posture
// and grabs new frames, and reports what goes wrong without moving when it should not.
#include <gtest/gtest.h>

#include "engine/session/look.h"

namespace saccade {
namespace {

class FakeHead : public HeadActuator {
 public:
  FakeHead(const HeadModel& model, JointState q) : model_(model), q_(q) {}
  JointState State() const override { return q_; }
  const std::array<JointLimit, kNumJoints>& Limits() const override { return model_.limits(); }
  HeadMoveResult MoveTo(const JointState& target) override {
    HeadMoveResult r;
    ++moves;
    if (refuse) {
      r.error = "motor 3 does not answer";
      r.reached = q_;
      return r;
    }
    q_ = target;
    r.ok = true;
    r.reached = q_;
    r.duration_s = 0.1;
    return r;
  }
  bool refuse = false;
  int moves = 0;

 private:
  const HeadModel& model_;
  JointState q_;
};

class FakeCameras : public FrameSource {
 public:
  explicit FakeCameras(const HeadActuator& head) : head_(head) {}
  FrameResult Grab() override {
    FrameResult r;
    ++grabs;
    if (unplugged) {
      r.error = "/dev/video2 disappeared";
      return r;
    }
    for (auto& image : r.frames.images) image = cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0));
    r.frames.joints = head_.State();
    r.ok = true;
    return r;
  }
  bool unplugged = false;
  int grabs = 0;

 private:
  const HeadActuator& head_;
};

struct Rig {
  Head head = LoadHead(DefaultHeadDirectory());
  JointState start = {0.22, 0.0, 0.0, 0.16, 0.13, -0.048, 0.048};
  Rig() { head.world_from_base.translation() = Eigen::Vector3d(0, 0, 0.38); }
};

TEST(Look, MovesToTheSolvedPostureAndGrabsTheFramesThere) {
  const Rig rig;
  FakeHead actuator(rig.head.model, rig.start);
  FakeCameras cameras(actuator);
  const Eigen::Vector3d target(0.9, 0.25, 0.08);
  const LookReport r = LookAt(rig.head, actuator, cameras, target);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.moved);
  EXPECT_EQ(actuator.moves, 1);
  EXPECT_EQ(cameras.grabs, 1);
  EXPECT_EQ(r.before, rig.start);
  EXPECT_EQ(actuator.State(), r.gaze.joints);
  EXPECT_EQ(r.frames.frames.joints, r.gaze.joints);
  EXPECT_LT(FovealResidualPx(rig.head, CameraId::kFovealLeft, actuator.State(), target), 0.1);
  EXPECT_LT(FovealResidualPx(rig.head, CameraId::kFovealRight, actuator.State(), target), 0.1);
}

TEST(Look, LooksAtAHypothesisCentroidAndNamesTheIdsWhenOneIsMissing) {
  const Rig rig;
  FakeHead actuator(rig.head.model, rig.start);
  FakeCameras cameras(actuator);
  HypothesisReport hypotheses;
  hypotheses.hypotheses.resize(2);
  hypotheses.hypotheses[0].id = 3;
  hypotheses.hypotheses[0].centroid = {0.8, -0.2, 0.05};
  hypotheses.hypotheses[1].id = 5;
  hypotheses.hypotheses[1].centroid = {1.1, 0.3, 0.1};
  const LookReport r = LookAtHypothesis(rig.head, actuator, cameras, hypotheses, 5);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.target, hypotheses.hypotheses[1].centroid);
  const LookReport missing = LookAtHypothesis(rig.head, actuator, cameras, hypotheses, 4);
  EXPECT_FALSE(missing.ok);
  EXPECT_NE(missing.error.find("no hypothesis 4"), std::string::npos) << missing.error;
  EXPECT_NE(missing.error.find("3, 5"), std::string::npos) << missing.error;
  EXPECT_EQ(actuator.moves, 1);
}

TEST(Look, StaysForATargetBehindTheHeadAndReportsIt) {
  const Rig rig;
  FakeHead actuator(rig.head.model, rig.start);
  FakeCameras cameras(actuator);
  const LookReport r = LookAt(rig.head, actuator, cameras, {-1.0, 0.0, 0.6});
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.moved);
  EXPECT_NE(r.error, "");
  EXPECT_EQ(actuator.moves, 0);
  EXPECT_EQ(cameras.grabs, 0);
  EXPECT_EQ(actuator.State(), rig.start);
}

TEST(Look, MovesToTheBestPostureOnlyWhenItBringsTheTargetNearTheFovealCentres) {
  const Rig rig;
  {
    // Behind and to the left: the best posture leaves the target far outside the foveal images.
    FakeHead actuator(rig.head.model, rig.start);
    FakeCameras cameras(actuator);
    const LookReport r = LookAt(rig.head, actuator, cameras, {-1.0, 0.3, 0.5});
    EXPECT_FALSE(r.ok);
    EXPECT_GT(r.gaze.max_residual_px, 200);
    EXPECT_FALSE(r.moved);
    EXPECT_EQ(actuator.moves, 0);
  }
  {
    // Three solver iterations and an impossible tolerance: unreachable, but nearly centred.
    FakeHead actuator(rig.head.model, rig.start);
    FakeCameras cameras(actuator);
    LookOptions options;
    options.gaze.max_iterations = 3;
    options.gaze.tolerance_px = options.gaze.reachable_px = 1e-12;
    const LookReport r = LookAt(rig.head, actuator, cameras, {0.9, 0.3, 0.05}, options);
    EXPECT_FALSE(r.ok);
    EXPECT_FALSE(r.gaze.reachable);
    EXPECT_LT(r.gaze.max_residual_px, 200);
    EXPECT_TRUE(r.moved);
    EXPECT_EQ(cameras.grabs, 1);
    EXPECT_NE(r.error, "");
  }
}

TEST(Look, ReportsARefusedMoveAndALostCamera) {
  const Rig rig;
  FakeHead actuator(rig.head.model, rig.start);
  FakeCameras cameras(actuator);
  actuator.refuse = true;
  const LookReport refused = LookAt(rig.head, actuator, cameras, {0.9, 0.0, 0.05});
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.error.find("motor 3 does not answer"), std::string::npos) << refused.error;
  EXPECT_EQ(cameras.grabs, 0);
  actuator.refuse = false;
  cameras.unplugged = true;
  const LookReport lost = LookAt(rig.head, actuator, cameras, {0.9, 0.0, 0.05});
  EXPECT_FALSE(lost.ok);
  EXPECT_TRUE(lost.moved);
  EXPECT_NE(lost.error.find("/dev/video2 disappeared"), std::string::npos) << lost.error;
}

}  // namespace
}  // namespace saccade
