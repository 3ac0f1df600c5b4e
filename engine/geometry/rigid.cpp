#include "engine/geometry/rigid.h"

#include <cmath>
#include <stdexcept>

namespace saccade {

Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Isometry3d MakeIsometry(const Eigen::Vector3d& translation, double roll, double pitch, double yaw) {
  Isometry3d t = Isometry3d::Identity();
  t.linear() = RotationFromRpy(roll, pitch, yaw);
  t.translation() = translation;
  return t;
}

Isometry3d IsometryFromRowMajor(const std::array<double, 16>& m) {
  Eigen::Matrix4d mat;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) mat(r, c) = m[static_cast<size_t>(4 * r + c)];
  if (!mat.allFinite()) throw std::invalid_argument("transform has non-finite entries");
  const Eigen::Matrix3d rot = mat.topLeftCorner<3, 3>();
  if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-6 || std::abs(rot.determinant() - 1.0) > 1e-6) {
    throw std::invalid_argument("transform's 3x3 block is not a rotation");
  }
  if ((mat.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-12) {
    throw std::invalid_argument("transform's last row is not 0 0 0 1");
  }
  Isometry3d t = Isometry3d::Identity();
  t.linear() = rot;
  t.translation() = mat.topRightCorner<3, 1>();
  return t;
}

std::array<double, 16> RowMajor(const Isometry3d& t) {
  std::array<double, 16> m{};
  const Eigen::Matrix4d mat = t.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[static_cast<size_t>(4 * r + c)] = mat(r, c);
  return m;
}

double RotationAngle(const Isometry3d& t) { return Eigen::AngleAxisd(t.rotation()).angle(); }

}  // namespace saccade
