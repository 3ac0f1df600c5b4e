#include "engine/geometry/camera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace saccade {

std::string CameraIntrinsics::Problem() const {
  std::ostringstream out;
  if (width <= 0 || height <= 0) {
    out << "image size " << width << "x" << height << " is not positive";
  } else if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    out << "focal lengths fx=" << fx << ", fy=" << fy << " must be positive and finite";
  } else if (!std::isfinite(cx) || !std::isfinite(cy)) {
    out << "principal point is not finite";
  } else if (!(distortion.empty() || distortion.size() == 4 || distortion.size() == 5 || distortion.size() == 8)) {
    out << "distortion has " << distortion.size() << " coefficients; expected 0, 4, 5 or 8";
  } else {
    for (double d : distortion) {
      if (!std::isfinite(d)) {
        out << "a distortion coefficient is not finite";
        break;
      }
    }
  }
  return out.str();
}

void CameraIntrinsics::Check() const {
  if (const std::string problem = Problem(); !problem.empty()) {
    throw std::invalid_argument("camera intrinsics: " + problem);
  }
}

bool CameraIntrinsics::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

double CameraIntrinsics::HorizontalFov() const {
  return std::atan((cx + 0.5) / fx) + std::atan((width - 0.5 - cx) / fx);
}

PinholeCamera::PinholeCamera(CameraIntrinsics intrinsics) : k_(std::move(intrinsics)) { k_.Check(); }

Eigen::Vector2d PinholeCamera::Distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian) const {
  const auto& d = k_.distortion;
  const double x = xy.x(), y = xy.y();
  if (!k_.HasDistortion()) {
    if (jacobian) jacobian->setIdentity();
    return xy;
  }
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3];
  const double k3 = d.size() >= 5 ? d[4] : 0.0;
  const double k4 = d.size() >= 8 ? d[5] : 0.0;
  const double k5 = d.size() >= 8 ? d[6] : 0.0;
  const double k6 = d.size() >= 8 ? d[7] : 0.0;
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double num = 1 + k1 * r2 + k2 * r4 + k3 * r6;
  const double den = 1 + k4 * r2 + k5 * r4 + k6 * r6;
  const double radial = num / den;
  const Eigen::Vector2d out(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                            y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
  if (jacobian) {
    // d(radial)/d(r2) by the quotient rule, then the chain rule through r2 = x^2 + y^2.
    const double dnum = k1 + 2 * k2 * r2 + 3 * k3 * r4;
    const double dden = k4 + 2 * k5 * r2 + 3 * k6 * r4;
    const double drad = (dnum * den - num * dden) / (den * den);
    const double drad_dx = drad * 2 * x, drad_dy = drad * 2 * y;
    (*jacobian)(0, 0) = radial + x * drad_dx + 2 * p1 * y + 6 * p2 * x;
    (*jacobian)(0, 1) = x * drad_dy + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 0) = y * drad_dx + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 1) = radial + y * drad_dy + 6 * p1 * y + 2 * p2 * x;
  }
  return out;
}

Eigen::Vector2d PinholeCamera::NormalizedToPixel(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d d = Distort(normalized, nullptr);
  return {k_.fx * d.x() + k_.cx, k_.fy * d.y() + k_.cy};
}

std::optional<Eigen::Vector2d> PinholeCamera::Project(const Eigen::Vector3d& point_in_cam, double min_depth) const {
  if (!(point_in_cam.z() > min_depth)) return std::nullopt;
  return NormalizedToPixel(point_in_cam.head<2>() / point_in_cam.z());
}

Eigen::Vector2d PinholeCamera::PixelToNormalized(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d target((pixel.x() - k_.cx) / k_.fx, (pixel.y() - k_.cy) / k_.fy);
  if (!k_.HasDistortion()) return target;
  // Newton's method on Distort(xy) = target, started at the distorted point itself.
  Eigen::Vector2d xy = target;
  for (int iteration = 0; iteration < 50; ++iteration) {
    Eigen::Matrix2d jacobian;
    const Eigen::Vector2d residual = Distort(xy, &jacobian) - target;
    if (residual.norm() < 1e-14) break;
    const Eigen::Vector2d step = jacobian.inverse() * residual;
    if (!step.allFinite()) break;
    xy -= step;
  }
  return xy;
}

Eigen::Vector3d PinholeCamera::PixelToRay(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d xy = PixelToNormalized(pixel);
  return Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
}

Eigen::Vector3d PinholeCamera::Unproject(const Eigen::Vector2d& pixel, double depth) const {
  const Eigen::Vector2d xy = PixelToNormalized(pixel);
  return Eigen::Vector3d(xy.x() * depth, xy.y() * depth, depth);
}

bool PinholeCamera::InImage(const Eigen::Vector2d& pixel, double margin) const {
  return pixel.x() >= -0.5 + margin && pixel.y() >= -0.5 + margin && pixel.x() < k_.width - 0.5 - margin &&
         pixel.y() < k_.height - 0.5 - margin;
}

}  // namespace saccade
