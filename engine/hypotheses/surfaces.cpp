#include "engine/hypotheses/surfaces.h"

#include <Eigen/Dense>
#include <algorithm>

namespace saccade {
namespace {

/// Orthonormal basis (u, v) of the plane perpendicular to `up`.
void Basis(const Eigen::Vector3d& up, Eigen::Vector3d* u, Eigen::Vector3d* v) {
  const Eigen::Vector3d n = up.normalized();
  *u = (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
  *v = n.cross(*u);
}

/// Circle through three 2-D points; false when they are (nearly) collinear.
bool Circle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, Eigen::Vector2d* centre,
            double* radius) {
  const double d = 2 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
  if (std::abs(d) < 1e-12) return false;
  const double a2 = a.squaredNorm(), b2 = b.squaredNorm(), c2 = c.squaredNorm();
  *centre = Eigen::Vector2d((a2 * (b.y() - c.y()) + b2 * (c.y() - a.y()) + c2 * (a.y() - b.y())) / d,
                            (a2 * (c.x() - b.x()) + b2 * (a.x() - c.x()) + c2 * (b.x() - a.x())) / d);
  *radius = (a - *centre).norm();
  return std::isfinite(*radius);
}

}  // namespace

bool PlaneEstimator::Fit(const std::array<Eigen::Vector3d, 3>& s, Model* m) const {
  const Eigen::Vector3d n = (s[1] - s[0]).cross(s[2] - s[0]);
  const double len = n.norm();
  if (len < 1e-9) return false;
  m->normal = n / len;
  m->offset = m->normal.dot(s[0]);
  return true;
}

bool PlaneEstimator::Refine(const std::vector<Eigen::Vector3d>& inliers, Model* m) const {
  if (inliers.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : inliers) mean += p;
  mean /= static_cast<double>(inliers.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : inliers) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return false;
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.dot(m->normal) < 0) n = -n;
  m->normal = n;
  m->offset = n.dot(mean);
  return true;
}

bool HorizontalPlaneEstimator::Fit(const std::array<Eigen::Vector3d, 1>& s, Model* m) const {
  m->normal = up.normalized();
  m->offset = m->normal.dot(s[0]);
  return true;
}

bool HorizontalPlaneEstimator::Refine(const std::vector<Eigen::Vector3d>& inliers, Model* m) const {
  if (inliers.empty()) return false;
  // The median height: points of objects standing on the plane, within the threshold of it, would
  // pull a mean upwards.
  std::vector<double> heights;
  heights.reserve(inliers.size());
  for (const auto& p : inliers) heights.push_back(m->normal.dot(p));
  std::nth_element(heights.begin(), heights.begin() + static_cast<long>(heights.size() / 2), heights.end());
  m->offset = heights[heights.size() / 2];
  return true;
}

bool SphereEstimator::Fit(const std::array<Eigen::Vector3d, 4>& s, Model* m) const {
  // |x - c|^2 = r^2 for the four points; subtracting the first removes r: 2 (x_i - x_0) . c = |x_i|^2 - |x_0|^2.
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
  for (int i = 1; i < 4; ++i) {
    a.row(i - 1) = 2 * (s[static_cast<size_t>(i)] - s[0]).transpose();
    b(i - 1) = s[static_cast<size_t>(i)].squaredNorm() - s[0].squaredNorm();
  }
  if (std::abs(a.determinant()) < 1e-12) return false;
  m->centre = a.partialPivLu().solve(b);
  m->radius = (s[0] - m->centre).norm();
  return m->radius >= min_radius && m->radius <= max_radius;
}

bool SphereEstimator::Refine(const std::vector<Eigen::Vector3d>& inliers, Model* m) const {
  if (inliers.size() < 4) return false;
  // |x|^2 = 2 c . x + (r^2 - |c|^2): linear in (c, k).
  Eigen::MatrixXd a(inliers.size(), 4);
  Eigen::VectorXd b(inliers.size());
  for (size_t i = 0; i < inliers.size(); ++i) {
    a.row(static_cast<Eigen::Index>(i)) << 2 * inliers[i].x(), 2 * inliers[i].y(), 2 * inliers[i].z(), 1.0;
    b(static_cast<Eigen::Index>(i)) = inliers[i].squaredNorm();
  }
  const Eigen::Vector4d x = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector3d c = x.head<3>();
  const double r2 = x(3) + c.squaredNorm();
  if (!(r2 > 0)) return false;
  const double r = std::sqrt(r2);
  if (r < min_radius || r > max_radius) return false;
  m->centre = c;
  m->radius = r;
  return true;
}

bool UprightCylinderEstimator::Fit(const std::array<Eigen::Vector3d, 3>& s, Model* m) const {
  Eigen::Vector3d u, v;
  Basis(up, &u, &v);
  Eigen::Vector2d centre;
  double radius = 0;
  if (!Circle({u.dot(s[0]), v.dot(s[0])}, {u.dot(s[1]), v.dot(s[1])}, {u.dot(s[2]), v.dot(s[2])}, &centre, &radius)) {
    return false;
  }
  if (radius < min_radius || radius > max_radius) return false;
  m->axis = up.normalized();
  m->point_on_axis = centre.x() * u + centre.y() * v;
  m->radius = radius;
  return true;
}

double UprightCylinderEstimator::Residual(const Model& m, const Eigen::Vector3d& x) const {
  const Eigen::Vector3d d = x - m.point_on_axis;
  return std::abs((d - d.dot(m.axis) * m.axis).norm() - m.radius);
}

bool UprightCylinderEstimator::Refine(const std::vector<Eigen::Vector3d>& inliers, Model* m) const {
  if (inliers.size() < 3) return false;
  Eigen::Vector3d u, v;
  Basis(m->axis, &u, &v);
  // Kasa circle fit: x^2 + y^2 = 2 a x + 2 b y + c.
  Eigen::MatrixXd a(inliers.size(), 3);
  Eigen::VectorXd b(inliers.size());
  for (size_t i = 0; i < inliers.size(); ++i) {
    const double x = u.dot(inliers[i]), y = v.dot(inliers[i]);
    a.row(static_cast<Eigen::Index>(i)) << 2 * x, 2 * y, 1.0;
    b(static_cast<Eigen::Index>(i)) = x * x + y * y;
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  const double r2 = s(2) + s(0) * s(0) + s(1) * s(1);
  if (!(r2 > 0)) return false;
  const double r = std::sqrt(r2);
  if (r < min_radius || r > max_radius) return false;
  m->point_on_axis = s(0) * u + s(1) * v;
  m->radius = r;
  return true;
}

}  // namespace saccade
