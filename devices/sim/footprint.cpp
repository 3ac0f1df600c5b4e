#include "devices/sim/footprint.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace saccade::sim {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double PointSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

Polygon ConvexHull(const std::vector<Eigen::Vector2d>& input) {
  std::vector<Eigen::Vector2d> pts = input;
  std::sort(pts.begin(), pts.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  Polygon hull(2 * pts.size());
  size_t k = 0;
  for (const auto& p : pts) {  // lower hull (Andrew's monotone chain)
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

Polygon Place(const Polygon& polygon, double x, double y, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Polygon out;
  out.reserve(polygon.size());
  for (const auto& p : polygon) out.emplace_back(c * p.x() - s * p.y() + x, s * p.x() + c * p.y() + y);
  return out;
}

bool ConvexOverlap(const Polygon& a, const Polygon& b) {
  for (const Polygon* poly : {&a, &b}) {
    for (size_t i = 0; i < poly->size(); ++i) {
      const Eigen::Vector2d e = (*poly)[(i + 1) % poly->size()] - (*poly)[i];
      if (e.squaredNorm() < 1e-18) continue;  // repeated vertex: no edge, no separating axis
      const Eigen::Vector2d axis(-e.y(), e.x());
      double amin = std::numeric_limits<double>::max(), amax = -amin, bmin = amin, bmax = -amin;
      for (const auto& p : a) {
        amin = std::min(amin, axis.dot(p));
        amax = std::max(amax, axis.dot(p));
      }
      for (const auto& p : b) {
        bmin = std::min(bmin, axis.dot(p));
        bmax = std::max(bmax, axis.dot(p));
      }
      if (amax <= bmin || bmax <= amin) return false;
    }
  }
  return true;
}

double ConvexDistance(const Polygon& a, const Polygon& b) {
  if (ConvexOverlap(a, b)) return 0.0;
  double best = std::numeric_limits<double>::max();
  for (const Polygon* p : {&a, &b}) {
    const Polygon* q = p == &a ? &b : &a;
    for (const auto& v : *p) {
      for (size_t i = 0; i < q->size(); ++i) best = std::min(best, PointSegment(v, (*q)[i], (*q)[(i + 1) % q->size()]));
    }
  }
  return best;
}

bool InsideRect(const Polygon& polygon, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double margin) {
  for (const auto& p : polygon) {
    if (p.x() < lo.x() + margin || p.y() < lo.y() + margin || p.x() > hi.x() - margin || p.y() > hi.y() - margin) {
      return false;
    }
  }
  return true;
}

}  // namespace saccade::sim
