#pragma once
// Rigid transforms, named by their frames: `b_from_a` maps coordinates in frame a to frame b,
// so `world_from_cam * point_in_cam` is the point in world coordinates. Metres and radians.

#include <Eigen/Geometry>
#include <array>

namespace saccade {

using Isometry3d = Eigen::Isometry3d;

/// Rotation from roll, pitch, yaw about fixed x, y, z axes (URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw);
/// Rigid transform from a translation and URDF-style roll, pitch, yaw.
Isometry3d MakeIsometry(const Eigen::Vector3d& translation, double roll, double pitch, double yaw);
/// Rigid transform from a row-major 4x4 matrix; throws std::invalid_argument unless its top-left
/// 3x3 block is a rotation (orthonormal, determinant +1, to 1e-6) and its last row is 0 0 0 1.
Isometry3d IsometryFromRowMajor(const std::array<double, 16>& m);
/// Row-major 4x4 matrix of a rigid transform.
std::array<double, 16> RowMajor(const Isometry3d& t);
/// Angle in radians of the rotation part of a transform.
double RotationAngle(const Isometry3d& t);

}  // namespace saccade
