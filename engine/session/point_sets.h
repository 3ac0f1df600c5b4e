#pragma once
// Sets of points of a feature cloud (sorted indices into it) and how the session carries them
// from one view to the next.

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/hypotheses/surfaces.h"
#include "engine/validation/validation.h"

namespace saccade {

/// Every point of `cloud`.
std::vector<int> AllPoints(const FeatureCloud& cloud);
/// `points` of one cloud carried into another by `matches` (before -> after), sorted, unique.
std::vector<int> Carry(const std::vector<int>& points, const std::vector<FeatureMatch>& matches);
/// Points of `cloud` within `radius` of any of `points` of `from` moved by `motion`.
std::vector<int> NearPoints(const FeatureCloud& cloud, const FeatureCloud& from, const std::vector<int>& points,
                            const Isometry3d& motion, double radius);
/// The "after" side of `matches`, sorted, unique.
std::vector<int> AfterPoints(const std::vector<FeatureMatch>& matches);
/// The "before" side of `matches`, sorted, unique.
std::vector<int> BeforePoints(const std::vector<FeatureMatch>& matches);
/// Sorted, unique union.
std::vector<int> Union(std::vector<int> a, const std::vector<int>& b);
/// Whether the pixel nearest `image_point` lies in `mask` (CV_8U, non-zero inside).
bool InMask(const cv::Point2f& image_point, const cv::Mat& mask);
/// The points of `cloud` whose left image position lies in `mask` (CV_8U, non-zero inside).
std::vector<int> PointsInMask(const FeatureCloud& cloud, const cv::Mat& mask);
/// Of `points` of `cloud`, those within `radius` (metres) of the vertical line through `at`
/// (world frame; `up` is the world's vertical, any length): an object's points around where it
/// stands, whatever its height.
std::vector<int> PointsNearVertical(const FeatureCloud& cloud, const std::vector<int>& points,
                                    const Eigen::Vector3d& at, const Eigen::Vector3d& up, double radius);
/// The points of `cloud` where the head looks at `at`. With a table (normal up): those more than
/// `table_threshold` and at most `height` above it, within `radius` of the vertical line through
/// `at` (an object standing there); without one: those within `radius` of `at`.
std::vector<int> PointsAtFixation(const FeatureCloud& cloud, const Eigen::Vector3d& at,
                                  const std::optional<PlaneModel>& table, double table_threshold, double radius,
                                  double height);

}  // namespace saccade
