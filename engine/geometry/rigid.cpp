#include "engine/geometry/rigid.h"

#include <cmath>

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

}  // namespace saccade
