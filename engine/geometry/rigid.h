#pragma once
// Rigid transforms, named by their frames: `b_from_a` maps coordinates in frame a to frame b,
// so `world_from_cam * point_in_cam` is the point in world coordinates. Metres and radians.

#include <Eigen/Geometry>

namespace saccade {

using Isometry3d = Eigen::Isometry3d;

/// Rotation from roll, pitch, yaw about fixed x, y, z axes (URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw);
/// Rigid transform from a translation and URDF-style roll, pitch, yaw.
Isometry3d MakeIsometry(const Eigen::Vector3d& translation, double roll, double pitch, double yaw);

}  // namespace saccade
