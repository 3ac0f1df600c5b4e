#include "engine/geometry/head_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/geometry/calibration_io.h"

namespace saccade {
namespace {

// Rotations written out by hand, independent of the code under test.
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

// The geometry of assets/head/head.urdf.
const Eigen::Vector3d kHeadTilt(0, 0, 0.12), kEyes(0.06, 0, 0.10), kLeftEye(0, 0.0465, 0), kRightEye(0, -0.0465, 0);
const Eigen::Vector3d kFoveal(0.02, 0, 0.0125), kPeripheral(0.02, 0, -0.0125);
// Optical frame in its eye link: z forward (+x), x right (-y), y down (-z).
Eigen::Matrix3d EyeFromOptical() {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  return r;
}

HeadModel Model() { return HeadModel::FromUrdfFile(DefaultHeadDirectory() + "/head.urdf"); }

void ExpectPose(const Isometry3d& actual, const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation,
                const std::string& what) {
  EXPECT_LT((actual.translation() - position).norm(), 1e-9)
      << what << ": position " << actual.translation().transpose() << " expected " << position.transpose();
  EXPECT_LT((actual.linear() - rotation).norm(), 1e-9) << what << ": rotation";
}

TEST(HeadModel, ReadsTheSevenJointsInOrderWithTheirLimits) {
  const HeadModel head = Model();
  const auto& l = head.limits();
  EXPECT_NEAR(l[Index(JointId::kNeckPitch)].upper, M_PI / 4, 1e-5);
  EXPECT_NEAR(l[Index(JointId::kNeckRoll)].lower, -M_PI / 4, 1e-5);
  EXPECT_NEAR(l[Index(JointId::kNeckYaw)].upper, M_PI / 4, 1e-5);
  EXPECT_NEAR(l[Index(JointId::kHeadTilt)].lower, -M_PI / 4, 1e-5);
  EXPECT_NEAR(l[Index(JointId::kEyesTilt)].lower, -M_PI / 6, 1e-5);
  EXPECT_NEAR(l[Index(JointId::kEyesTilt)].upper, M_PI / 4, 1e-5);
  EXPECT_NEAR(l[Index(JointId::kLeftEyePan)].upper, M_PI / 6, 1e-5);
  EXPECT_NEAR(l[Index(JointId::kRightEyePan)].lower, -M_PI / 6, 1e-5);
  for (const auto& limit : l) EXPECT_GT(limit.velocity, 0);
}

TEST(HeadModel, ForwardKinematicsAtZeroMatchesTheDrawing) {
  const HeadModel head = Model();
  const JointState q{};
  const Eigen::Vector3d eyes = kHeadTilt + kEyes;
  ExpectPose(head.BaseFromCamera(CameraId::kFovealLeft, q), eyes + kLeftEye + kFoveal, EyeFromOptical(), "foveal left");
  ExpectPose(head.BaseFromCamera(CameraId::kPeripheralLeft, q), eyes + kLeftEye + kPeripheral, EyeFromOptical(),
             "peripheral left");
  ExpectPose(head.BaseFromCamera(CameraId::kFovealRight, q), eyes + kRightEye + kFoveal, EyeFromOptical(),
             "foveal right");
  ExpectPose(head.BaseFromCamera(CameraId::kPeripheralRight, q), eyes + kRightEye + kPeripheral, EyeFromOptical(),
             "peripheral right");
  // Baseline 93 mm between the eyes.
  const double baseline = (head.BaseFromCamera(CameraId::kFovealLeft, q).translation() -
                           head.BaseFromCamera(CameraId::kFovealRight, q).translation())
                              .norm();
  EXPECT_NEAR(baseline, 0.093, 1e-12);
}

TEST(HeadModel, ForwardKinematicsOfNeckJoints) {
  const HeadModel head = Model();
  const Eigen::Vector3d p0 = kHeadTilt + kEyes + kLeftEye + kFoveal;
  JointState q{};
  q[Index(JointId::kNeckYaw)] = 0.5;
  ExpectPose(head.BaseFromCamera(CameraId::kFovealLeft, q), Rz(0.5) * p0, Rz(0.5) * EyeFromOptical(), "neck yaw 0.5");
  q = {};
  q[Index(JointId::kNeckPitch)] = 0.4;
  ExpectPose(head.BaseFromCamera(CameraId::kFovealLeft, q), Ry(0.4) * p0, Ry(0.4) * EyeFromOptical(), "neck pitch 0.4");
  // Looking down: the optical axis points below the horizon.
  EXPECT_LT(head.BaseFromCamera(CameraId::kFovealLeft, q).linear().col(2).z(), -0.35);
  q = {};
  q[Index(JointId::kNeckRoll)] = -0.3;
  ExpectPose(head.BaseFromCamera(CameraId::kFovealLeft, q), Rx(-0.3) * p0, Rx(-0.3) * EyeFromOptical(), "neck roll");
  q = {};
  q[Index(JointId::kNeckPitch)] = 0.2;
  q[Index(JointId::kNeckYaw)] = -0.6;
  const Eigen::Matrix3d r = Ry(0.2) * Rz(-0.6);
  ExpectPose(head.BaseFromCamera(CameraId::kPeripheralRight, q), r * (kHeadTilt + kEyes + kRightEye + kPeripheral),
             r * EyeFromOptical(), "pitch then yaw");
}

TEST(HeadModel, ForwardKinematicsOfHeadAndEyeJoints) {
  const HeadModel head = Model();
  JointState q{};
  q[Index(JointId::kEyesTilt)] = 0.3;
  q[Index(JointId::kLeftEyePan)] = 0.2;
  q[Index(JointId::kRightEyePan)] = -0.25;
  q[Index(JointId::kHeadTilt)] = 0.1;
  const Eigen::Matrix3d tilt = Ry(0.1) * Ry(0.3);
  const Eigen::Vector3d left = kHeadTilt + Ry(0.1) * kEyes + tilt * (kLeftEye + Rz(0.2) * kPeripheral);
  ExpectPose(head.BaseFromCamera(CameraId::kPeripheralLeft, q), left, tilt * Rz(0.2) * EyeFromOptical(),
             "peripheral left, eyes tilted and panned");
  const Eigen::Vector3d right = kHeadTilt + Ry(0.1) * kEyes + tilt * (kRightEye + Rz(-0.25) * kFoveal);
  ExpectPose(head.BaseFromCamera(CameraId::kFovealRight, q), right, tilt * Rz(-0.25) * EyeFromOptical(),
             "foveal right, eyes tilted and panned");
  // Panning one eye does not move the other.
  JointState only_left{};
  only_left[Index(JointId::kLeftEyePan)] = 0.4;
  ExpectPose(head.BaseFromCamera(CameraId::kFovealRight, only_left), kHeadTilt + kEyes + kRightEye + kFoveal,
             EyeFromOptical(), "right eye while the left pans");
}

TEST(HeadModel, PeripheralAndFovealCamerasOfAnEyeStayRigidlyMounted) {
  const HeadModel head = Model();
  JointState a{}, b{};
  b = {0.3, -0.2, 0.5, -0.4, 0.6, -0.5, 0.45};
  const Isometry3d fa =
      head.BaseFromCamera(CameraId::kFovealLeft, a).inverse() * head.BaseFromCamera(CameraId::kPeripheralLeft, a);
  const Isometry3d fb =
      head.BaseFromCamera(CameraId::kFovealLeft, b).inverse() * head.BaseFromCamera(CameraId::kPeripheralLeft, b);
  EXPECT_LT((fa.matrix() - fb.matrix()).norm(), 1e-12);
  EXPECT_NEAR(fa.translation().norm(), 0.025, 1e-12);
}

TEST(HeadModel, RefusesJointStatesOutsideTheLimitsWithAMessage) {
  const HeadModel head = Model();
  JointState q{};
  EXPECT_NO_THROW(head.CheckJointState(q));
  q[Index(JointId::kNeckYaw)] = 1.0;
  try {
    head.CheckJointState(q);
    FAIL() << "neck_yaw = 1.0 rad was accepted";
  } catch (const JointLimitError& e) {
    EXPECT_NE(std::string(e.what()).find("neck_yaw"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside"), std::string::npos) << e.what();
  }
  q = {};
  q[Index(JointId::kEyesTilt)] = 0.7;  // allowed: eyes tilt goes to +45 degrees
  EXPECT_NO_THROW(head.CheckJointState(q));
  q[Index(JointId::kEyesTilt)] = -0.6;  // below -30 degrees
  EXPECT_THROW(head.CheckJointState(q), JointLimitError);
  q = {};
  q[Index(JointId::kRightEyePan)] = std::nan("");
  EXPECT_THROW(head.CheckJointState(q), JointLimitError);
  q = {};
  q[Index(JointId::kLeftEyePan)] = -2.0;
  EXPECT_NEAR(head.Clamp(q)[Index(JointId::kLeftEyePan)], -M_PI / 6, 1e-5);
}

TEST(HeadModel, StereoCalibrationFilesAgreeWithTheUrdf) {
  const HeadModel head = Model();
  const JointState q{};
  for (const auto& [pair, left, right] :
       {std::tuple{"peripheral", CameraId::kPeripheralLeft, CameraId::kPeripheralRight},
        std::tuple{"foveal", CameraId::kFovealLeft, CameraId::kFovealRight}}) {
    const StereoCalibration c = ReadStereoCalibration(DefaultHeadDirectory() + "/" + pair + "_stereo.yml");
    const Isometry3d right_from_left = head.BaseFromCamera(right, q).inverse() * head.BaseFromCamera(left, q);
    EXPECT_LT((right_from_left.matrix() - c.right_from_left.matrix()).norm(), 1e-9) << pair;
    const Head full = LoadHead(DefaultHeadDirectory());
    EXPECT_DOUBLE_EQ(c.left.fx, full.intrinsics[Index(left)].fx) << pair;
    EXPECT_DOUBLE_EQ(c.right.fx, full.intrinsics[Index(right)].fx) << pair;
  }
}

TEST(HeadModel, ModelCamerasAreWideAndNarrow) {
  const Head head = LoadHead(DefaultHeadDirectory());
  EXPECT_NEAR(head.intrinsics[Index(CameraId::kPeripheralLeft)].fx, 533, 1);
  EXPECT_NEAR(head.intrinsics[Index(CameraId::kFovealRight)].fx, 1600, 1);
  EXPECT_EQ(head.intrinsics[Index(CameraId::kFovealRight)].width, 640);
  EXPECT_EQ(head.intrinsics[Index(CameraId::kFovealRight)].height, 480);
  // A loaded head stands at the world origin until placed (the pose was once left uninitialised).
  EXPECT_TRUE(head.world_from_base.isApprox(Isometry3d::Identity()));
  EXPECT_TRUE(
      head.WorldFromCamera(CameraId::kFovealLeft, {}).isApprox(head.model.BaseFromCamera(CameraId::kFovealLeft, {})));
}

std::string UrdfWithout(const std::string& joint, const std::string& link = "") {
  std::ifstream in(DefaultHeadDirectory() + "/head.urdf");
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  const size_t start = text.find("<joint name=\"" + joint + "\"");
  const size_t end = text.find("</joint>", start) + 8;
  text.erase(start, end - start);
  if (!link.empty()) {
    const std::string tag = "<link name=\"" + link + "\"/>";
    text.erase(text.find(tag), tag.size());
  }
  return text;
}

TEST(HeadModel, BadUrdfIsRefusedWithTheProblem) {
  try {
    HeadModel::FromUrdfString("<robot name='x'><link name=", "bad.urdf");
    FAIL();
  } catch (const HeadModelError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.urdf"), std::string::npos) << e.what();
  }
  try {
    HeadModel::FromUrdfString(UrdfWithout("eyes_tilt"), "no_tilt.urdf");
    FAIL();
  } catch (const HeadModelError& e) {
    EXPECT_NE(std::string(e.what()).find("no_tilt.urdf"), std::string::npos) << e.what();
  }
  try {
    HeadModel::FromUrdfString(UrdfWithout("right_foveal_mount", "foveal_right_optical"), "no_camera.urdf");
    FAIL();
  } catch (const HeadModelError& e) {
    EXPECT_NE(std::string(e.what()).find("foveal_right_optical"), std::string::npos) << e.what();
  }
  EXPECT_THROW(HeadModel::FromUrdfFile("/nonexistent/head.urdf"), HeadModelError);
}

}  // namespace
}  // namespace saccade
