#include "engine/geometry/stereo.h"

namespace saccade {

StereoGeometry StereoGeometry::FromCalibration(const StereoCalibration& c) {
  StereoGeometry g;
  g.left = PinholeCamera(c.left);
  g.right = PinholeCamera(c.right);
  g.right_from_left = c.right_from_left;
  return g;
}

StereoGeometry HeadStereo(const Head& head, const JointState& q, bool foveal) {
  const CameraId l = foveal ? CameraId::kFovealLeft : CameraId::kPeripheralLeft;
  const CameraId r = foveal ? CameraId::kFovealRight : CameraId::kPeripheralRight;
  StereoGeometry g;
  g.left = head.Camera(l);
  g.right = head.Camera(r);
  g.world_from_left = head.WorldFromCamera(l, q);
  g.right_from_left = head.WorldFromCamera(r, q).inverse() * g.world_from_left;
  return g;
}

std::optional<Eigen::Vector3d> TriangulateMidpoint(const Eigen::Vector2d& left_normalized,
                                                   const Eigen::Vector2d& right_normalized,
                                                   const Isometry3d& right_from_left) {
  // Rays in the left frame: p = s * a (left), p = c + t * b (right camera centre c).
  const Isometry3d left_from_right = right_from_left.inverse();
  const Eigen::Vector3d a(left_normalized.x(), left_normalized.y(), 1.0);
  const Eigen::Vector3d b = left_from_right.linear() * Eigen::Vector3d(right_normalized.x(), right_normalized.y(), 1.0);
  const Eigen::Vector3d c = left_from_right.translation();
  // Minimise |s a - c - t b|^2 over s, t.
  const double aa = a.dot(a), bb = b.dot(b), ab = a.dot(b), ac = a.dot(c), bc = b.dot(c);
  const double det = aa * bb - ab * ab;
  if (det < 1e-14 * aa * bb) return std::nullopt;
  const double s = (ac * bb - ab * bc) / det;
  const double t = (ab * ac - aa * bc) / det;
  if (s <= 0 || t <= 0) return std::nullopt;
  return 0.5 * (s * a + c + t * b);
}

}  // namespace saccade
