#include "engine/session/point_sets.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace saccade {
namespace {

/// The distance of `x` from the vertical line through `at` (`up` of unit length).
double FromVertical(const Eigen::Vector3d& x, const Eigen::Vector3d& at, const Eigen::Vector3d& up) {
  const Eigen::Vector3d d = x - at;
  return (d - up.dot(d) * up).norm();
}

/// Point sets are sorted and hold each point once.
std::vector<int> SortedUnique(std::vector<int> points) {
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  return points;
}

}  // namespace

std::vector<int> AllPoints(const FeatureCloud& cloud) {
  std::vector<int> out(cloud.size());
  std::iota(out.begin(), out.end(), 0);
  return out;
}

std::vector<int> Carry(const std::vector<int>& points, const std::vector<FeatureMatch>& matches) {
  std::unordered_map<int, int> to;
  for (const auto& m : matches) to.emplace(m.before, m.after);
  std::vector<int> out;
  for (int p : points) {
    if (const auto it = to.find(p); it != to.end()) out.push_back(it->second);
  }
  return SortedUnique(std::move(out));
}

std::vector<int> NearPoints(const FeatureCloud& cloud, const FeatureCloud& from, const std::vector<int>& points,
                            const Isometry3d& motion, double radius) {
  std::vector<Eigen::Vector3d> moved;
  moved.reserve(points.size());
  for (int p : points) moved.push_back(motion * from.world[static_cast<size_t>(p)]);
  std::vector<int> out;
  const double r2 = radius * radius;
  for (size_t i = 0; i < cloud.size(); ++i) {
    for (const auto& m : moved) {
      if ((cloud.world[i] - m).squaredNorm() <= r2) {
        out.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  return out;
}

namespace {

/// One side of `matches` (`&FeatureMatch::before` or `after`), sorted, unique.
std::vector<int> Side(const std::vector<FeatureMatch>& matches, int FeatureMatch::*side) {
  std::vector<int> out;
  out.reserve(matches.size());
  for (const auto& m : matches) out.push_back(m.*side);
  return SortedUnique(std::move(out));
}

}  // namespace

std::vector<int> AfterPoints(const std::vector<FeatureMatch>& matches) { return Side(matches, &FeatureMatch::after); }

std::vector<int> BeforePoints(const std::vector<FeatureMatch>& matches) { return Side(matches, &FeatureMatch::before); }

std::vector<int> Union(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return SortedUnique(std::move(a));
}

bool InMask(const cv::Point2f& image_point, const cv::Mat& mask) {
  const int u = static_cast<int>(std::lround(image_point.x)), v = static_cast<int>(std::lround(image_point.y));
  return u >= 0 && v >= 0 && u < mask.cols && v < mask.rows && mask.at<uchar>(v, u) != 0;
}

std::vector<int> PointsInMask(const FeatureCloud& cloud, const cv::Mat& mask) {
  std::vector<int> out;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (InMask(cloud.image[i], mask)) out.push_back(static_cast<int>(i));
  return out;
}

std::vector<int> PointsNearVertical(const FeatureCloud& cloud, const std::vector<int>& points,
                                    const Eigen::Vector3d& at, const Eigen::Vector3d& up, double radius) {
  const Eigen::Vector3d vertical = up.normalized();
  std::vector<int> near;
  for (int i : points)
    if (FromVertical(cloud.world[static_cast<size_t>(i)], at, vertical) <= radius) near.push_back(i);
  return near;
}

std::vector<int> PointsAtFixation(const FeatureCloud& cloud, const Eigen::Vector3d& at,
                                  const std::optional<PlaneModel>& table, double table_threshold, double radius,
                                  double height) {
  std::vector<int> near;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& x = cloud.world[i];
    if (table) {
      const Eigen::Vector3d& up = table->normal;
      const double above = up.dot(x) - table->offset;
      if (above < table_threshold || above > height) continue;
      if (FromVertical(x, at, up) > radius) continue;
    } else if ((x - at).norm() > radius) {
      continue;
    }
    near.push_back(static_cast<int>(i));
  }
  return near;
}

}  // namespace saccade
