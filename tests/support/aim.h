#pragma once
// Test helper: turns the eyes (common tilt and both pans) so that a world point projects to the
// principal point of both foveal cameras. A plain fixed-point iteration on the angles, good
// enough to frame an object in a test; the gaze controller proper is engine/geometry's.

#include <cmath>

#include "engine/geometry/head_model.h"

namespace saccade::test {

inline JointState AimFovealAt(const Head& head, JointState q, const Eigen::Vector3d& target_in_world) {
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector3d l = head.WorldFromCamera(CameraId::kFovealLeft, q).inverse() * target_in_world;
    const Eigen::Vector3d r = head.WorldFromCamera(CameraId::kFovealRight, q).inverse() * target_in_world;
    q[Index(JointId::kEyesTilt)] += 0.5 * (std::atan2(l.y(), l.z()) + std::atan2(r.y(), r.z()));
    q[Index(JointId::kLeftEyePan)] -= std::atan2(l.x(), l.z());
    q[Index(JointId::kRightEyePan)] -= std::atan2(r.x(), r.z());
  }
  return q;
}

}  // namespace saccade::test
