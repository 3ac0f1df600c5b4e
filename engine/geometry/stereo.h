#pragma once
// A calibrated stereo pair at one instant: both cameras, their relative pose and where the left
// camera is in the world. Works for unrectified pairs (the head's verging eyes) and rectified ones.

#include <Eigen/Core>
#include <optional>

#include "engine/geometry/calibration_io.h"
#include "engine/geometry/camera.h"
#include "engine/geometry/head_model.h"
#include "engine/geometry/rigid.h"

namespace saccade {

struct StereoGeometry {
  PinholeCamera left, right;
  Isometry3d right_from_left = Isometry3d::Identity();
  Isometry3d world_from_left = Isometry3d::Identity();

  static StereoGeometry FromCalibration(const StereoCalibration& calibration);
};

/// The peripheral or foveal pair of a head at joint state q (poses from forward kinematics).
StereoGeometry HeadStereo(const Head& head, const JointState& q, bool foveal);

/// Triangulates a point from normalised (undistorted) image coordinates in both cameras by the
/// midpoint of the two rays' closest approach. Returns the point in the left camera's frame, or
/// nothing when the rays are parallel or the point lies behind either camera.
std::optional<Eigen::Vector3d> TriangulateMidpoint(const Eigen::Vector2d& left_normalized,
                                                   const Eigen::Vector2d& right_normalized,
                                                   const Isometry3d& right_from_left);

}  // namespace saccade
