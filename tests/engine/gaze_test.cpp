// Gaze control: the virtual-mechanism IK must bring targets on the table to the centre of both
// foveal images, within the joint limits, and say when it cannot.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "engine/geometry/gaze.h"

namespace saccade {
namespace {

/// The shipped head where the scenes put it: 0.38 m above the table top, looking along +x, in
/// the scenes' starting posture.
struct Fixture {
  Head head = LoadHead(DefaultHeadDirectory());
  JointState start = {0.22, 0.0, 0.0, 0.16, 0.13, -0.048, 0.048};
  Fixture() { head.world_from_base.translation() = Eigen::Vector3d(0, 0, 0.38); }
};

/// The target's distance to the principal point of a camera, by the pinhole formula written out
/// here (the shipped cameras have no distortion), independent of the solver's own function.
double PixelsFromCentre(const Head& head, CameraId camera, const JointState& q, const Eigen::Vector3d& target) {
  const Eigen::Vector3d p = head.WorldFromCamera(camera, q).inverse() * target;
  const CameraIntrinsics& k = head.intrinsics[static_cast<size_t>(Index(camera))];
  EXPECT_TRUE(k.distortion.empty() ||
              std::all_of(k.distortion.begin(), k.distortion.end(), [](double d) { return d == 0; }));
  if (p.z() <= 0) return 1e9;
  return std::hypot(k.fx * p.x() / p.z(), k.fy * p.y() / p.z());
}

/// Random points on the table (x 0.4..1.3 m, y -0.7..0.7 m, as in the scenes), from the table top
/// to 15 cm above it (where object centroids lie), 0.6 to 1.4 m from the head horizontally.
std::vector<Eigen::Vector3d> TableTargets(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0.4, 1.3), uy(-0.7, 0.7), uz(0.0, 0.15);
  std::vector<Eigen::Vector3d> out;
  while (static_cast<int>(out.size()) < n) {
    const double z = uz(rng), y = uy(rng), x = ux(rng);  // in turn (the order of arguments is unspecified)
    const Eigen::Vector3d p(x, y, z);
    const double d = p.head<2>().norm();
    if (d >= 0.6 && d <= 1.4) out.push_back(p);
  }
  return out;
}

TEST(Gaze, CentresTwoHundredTableTargetsInBothFovealImagesWithinTheLimits) {
  const Fixture f;
  std::vector<double> errors;
  double neck_motion = 0, eye_motion = 0, worst_ms = 0;
  int iterations = 0;
  for (const Eigen::Vector3d& target : TableTargets(200, 4)) {
    const GazeSolution s = SolveGaze(f.head, f.start, target);
    EXPECT_TRUE(s.reachable) << target.transpose() << ": " << s.message;
    EXPECT_EQ(f.head.model.LimitViolation(s.joints), "") << target.transpose();
    const double l = PixelsFromCentre(f.head, CameraId::kFovealLeft, s.joints, target);
    const double r = PixelsFromCentre(f.head, CameraId::kFovealRight, s.joints, target);
    EXPECT_NEAR(l, s.residual_px[0], 1e-6);
    EXPECT_NEAR(r, s.residual_px[1], 1e-6);
    errors.push_back(std::max(l, r));
    for (int j = 0; j < kNumJoints; ++j) {
      const double moved = std::abs(s.joints[static_cast<size_t>(j)] - f.start[static_cast<size_t>(j)]);
      (j < Index(JointId::kEyesTilt) ? neck_motion : eye_motion) += moved;
    }
    iterations += s.iterations;
    worst_ms = std::max(worst_ms, s.ms);
  }
  std::sort(errors.begin(), errors.end());
  std::printf("[ measured ] foveal error over 200 targets: median %.2e px, max %.2e px; %.1f iterations mean\n",
              errors[errors.size() / 2], errors.back(), iterations / 200.0);
  std::printf("[ measured ] mean joint motion: neck and head %.3f rad, eyes %.3f rad\n", neck_motion / 200,
              eye_motion / 200);
  EXPECT_LE(errors.back(), 3.0);
  // The eyes do most of the work, as a person's do.
  EXPECT_LT(neck_motion, eye_motion);
}

TEST(Gaze, MovesTheNeckLittleForATargetNearTheLineOfSightAndMoreForOneFarToTheSide) {
  const Fixture f;
  const Isometry3d cam = f.head.WorldFromCamera(CameraId::kFovealLeft, f.start);
  const Eigen::Vector3d ahead = cam.translation() + 1.0 * cam.linear().col(2);
  auto neck_motion = [&](const GazeSolution& s) {
    double m = 0;
    for (int j = 0; j < Index(JointId::kEyesTilt); ++j)
      m = std::max(m, std::abs(s.joints[static_cast<size_t>(j)] - f.start[static_cast<size_t>(j)]));
    return m;
  };
  const GazeSolution near = SolveGaze(f.head, f.start, ahead + Eigen::Vector3d(0, 0.05, 0));
  const GazeSolution far = SolveGaze(f.head, f.start, ahead + Eigen::Vector3d(0, 0.8, 0));
  ASSERT_TRUE(near.reachable) << near.message;
  ASSERT_TRUE(far.reachable) << far.message;
  std::printf("[ measured ] largest neck joint change: %.3f rad for a target 5 cm aside, %.3f rad for 80 cm\n",
              neck_motion(near), neck_motion(far));
  EXPECT_LT(neck_motion(near), 0.05);
  EXPECT_GT(neck_motion(far), 0.1);
  // Far to the side, the neck turns toward the target (+y is left: positive yaw).
  EXPECT_GT(far.joints[Index(JointId::kNeckYaw)], f.start[Index(JointId::kNeckYaw)] + 0.1);
  EXPECT_LT(near.max_residual_px, 0.05);
  EXPECT_LT(far.max_residual_px, 0.05);
}

TEST(Gaze, ReportsUnreachableTargetsWithTheBestPostureWithinTheLimits) {
  const Fixture f;
  // Straight behind the head: no posture puts it in front of the cameras.
  const GazeSolution behind = SolveGaze(f.head, f.start, {-1.0, 0.0, 0.6});
  EXPECT_FALSE(behind.reachable);
  EXPECT_NE(behind.message, "");
  EXPECT_EQ(f.head.model.LimitViolation(behind.joints), "");
  for (const Eigen::Vector3d& target : {Eigen::Vector3d(-1.0, 0.3, 0.5), Eigen::Vector3d(-0.3, -1.5, 0.4)}) {
    const GazeSolution s = SolveGaze(f.head, f.start, target);
    EXPECT_FALSE(s.reachable) << target.transpose();
    EXPECT_NE(s.message, "");
    EXPECT_EQ(f.head.model.LimitViolation(s.joints), "");
    // Behind and to one side: the best posture found presses against some limit.
    const auto& limits = f.head.model.limits();
    int at_limit = 0;
    for (int j = 0; j < kNumJoints; ++j) {
      const double q = s.joints[static_cast<size_t>(j)];
      at_limit += std::abs(q - limits[static_cast<size_t>(j)].upper) < 1e-6 ||
                  std::abs(q - limits[static_cast<size_t>(j)].lower) < 1e-6;
    }
    EXPECT_GE(at_limit, 1) << target.transpose();
  }
  // To the right and behind (110 degrees): the best posture turns right as far as it can.
  const GazeSolution s = SolveGaze(f.head, f.start, {-0.4, -1.1, 0.4});
  EXPECT_FALSE(s.reachable);
  EXPECT_NEAR(s.joints[Index(JointId::kNeckYaw)], f.head.model.limits()[Index(JointId::kNeckYaw)].lower, 1e-6);
  std::printf("[ measured ] target 110 degrees to the right: %s\n", s.message.c_str());
}

TEST(Gaze, RefusesAStartOutsideTheLimitsAndANonFiniteTarget) {
  const Fixture f;
  JointState bad = f.start;
  bad[Index(JointId::kNeckYaw)] = 2.0;
  EXPECT_THROW(SolveGaze(f.head, bad, {1, 0, 0}), JointLimitError);
  EXPECT_THROW(SolveGaze(f.head, f.start, {1, std::nan(""), 0}), std::invalid_argument);
  GazeOptions options;
  options.max_iterations = 0;
  EXPECT_THROW(SolveGaze(f.head, f.start, {1, 0, 0}, options), std::invalid_argument);
}

}  // namespace
}  // namespace saccade
