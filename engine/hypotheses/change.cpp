#include "engine/hypotheses/change.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "engine/util/parallel.h"

namespace saccade {

void ChangeOptions::Check() const { CheckRanges(*this, "change: "); }

namespace {

/// Component `k` of a labelling (cv::connectedComponentsWithStats) as a region.
ChangedRegion RegionOf(const cv::Mat& labels, const cv::Mat& stats, const cv::Mat& centroids, int k, int changed) {
  ChangedRegion r;
  r.found = true;
  r.changed_pixels = changed;
  r.area = stats.at<int>(k, cv::CC_STAT_AREA);
  r.box = cv::Rect(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                   stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
  r.mask = labels == k;
  r.centroid = {static_cast<float>(centroids.at<double>(k, 0)), static_cast<float>(centroids.at<double>(k, 1))};
  const int bottom = r.box.y + r.box.height - 1;
  double sum = 0;
  int count = 0;
  for (int x = r.box.x; x < r.box.x + r.box.width; ++x) {
    if (labels.at<int>(bottom, x) == k) {
      sum += x;
      ++count;
    }
  }
  r.foot = {static_cast<float>(sum / std::max(count, 1)), static_cast<float>(bottom)};
  return r;
}

}  // namespace

cv::Mat ChangedPixels(const cv::Mat& before, const cv::Mat& after, const ChangeOptions& options) {
  options.Check();
  if (before.empty() || after.empty()) throw std::invalid_argument("change: an empty image");
  if (before.size() != after.size() || before.type() != after.type())
    throw std::invalid_argument("change: the two images differ in size or type");
  if (before.depth() != CV_8U || (before.channels() != 1 && before.channels() != 3))
    throw std::invalid_argument("change: the images must be 8-bit grey or BGR");
  cv::Mat diff, mask;
  if (before.channels() == 3 && options.colour) {
    cv::Mat channels[3];
    cv::absdiff(before, after, diff);
    cv::split(diff, channels);
    diff = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  } else if (before.channels() == 3) {
    cv::Mat a, b;
    cv::cvtColor(before, a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(after, b, cv::COLOR_BGR2GRAY);
    cv::absdiff(a, b, diff);
  } else {
    cv::absdiff(before, after, diff);
  }
  cv::threshold(diff, mask, options.threshold, 255, cv::THRESH_BINARY);
  if (options.opening > 1)
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, {options.opening, options.opening}));
  return mask;
}

std::vector<ChangedRegion> ChangedRegions(const cv::Mat& before, const cv::Mat& after, const ChangeOptions& options) {
  return RegionsOfChange(ChangedPixels(before, after, options), options);
}

std::vector<ChangedRegion> RegionsOfChange(const cv::Mat& mask, const ChangeOptions& options) {
  options.Check();
  if (mask.type() != CV_8U) throw std::invalid_argument("change: the changed pixels must be CV_8U");
  const int changed = cv::countNonZero(mask);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<int> order;
  for (int k = 1; k < n; ++k)
    if (stats.at<int>(k, cv::CC_STAT_AREA) >= options.min_area) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
    return stats.at<int>(x, cv::CC_STAT_AREA) > stats.at<int>(y, cv::CC_STAT_AREA);
  });
  std::vector<ChangedRegion> out;
  for (int k : order) out.push_back(RegionOf(labels, stats, centroids, k, changed));
  if (out.empty()) {
    ChangedRegion none;
    none.changed_pixels = changed;
    out.push_back(std::move(none));
  }
  return out;
}

ChangedRegion LargestChange(const cv::Mat& before, const cv::Mat& after, const ChangeOptions& options) {
  return ChangedRegions(before, after, options).front();
}

ChangedRegion ArrivedPart(const cv::Mat& changed, const cv::Mat& table_before, const cv::Mat& table_after,
                          const ChangeOptions& options) {
  options.Check();
  if (changed.type() != CV_8U || table_before.size() != changed.size() || table_after.size() != changed.size() ||
      table_before.type() != CV_8U || table_after.type() != CV_8U)
    throw std::invalid_argument("change: the changed pixels and the table masks must be CV_8U of one size");
  ChangedRegion none;
  none.changed_pixels = cv::countNonZero(changed);
  cv::Mat arrived = changed & table_before & ~table_after;
  if (options.opening > 1)
    cv::morphologyEx(arrived, arrived, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, {options.opening, options.opening}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(arrived, labels, stats, centroids, 8, CV_32S);
  int largest = 0;
  for (int k = 1; k < n; ++k)
    if (stats.at<int>(k, cv::CC_STAT_AREA) >= options.min_area &&
        (largest == 0 || stats.at<int>(k, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)))
      largest = k;
  return largest > 0 ? RegionOf(labels, stats, centroids, largest, none.changed_pixels) : none;
}

cv::Mat ChangeAround(const ChangedRegion& part, const std::vector<ChangedRegion>& regions) {
  if (!part.found || part.mask.empty()) throw std::invalid_argument("change: the part to grow was not found");
  cv::Mat around = part.mask.clone();
  for (const ChangedRegion& region : regions) {
    if (!region.found) continue;
    if (region.mask.size() != part.mask.size() || region.mask.type() != CV_8U)
      throw std::invalid_argument("change: a changed region's mask differs in size or type from the part's");
    if (cv::countNonZero(region.mask & part.mask) > 0) around |= region.mask;
  }
  return around;
}

ChangedRegion ArrivedInPair(const ImagePair& before, const ImagePair& after, const cv::Mat& changed,
                            const StereoGeometry& geometry, const PlaneModel& table, const ParallaxOptions& parallax,
                            const ChangeOptions& options) {
  auto on_table = [&](const ImagePair& pair) {
    return AgainstTable(pair.left, pair.right, geometry, table, parallax).table;
  };
  cv::Mat table_before, table_after;
  RunBoth([&] { table_before = on_table(before); }, [&] { table_after = on_table(after); });
  return ArrivedPart(changed, table_before, table_after, options);
}

std::optional<Eigen::Vector3d> RegionOnTable(const ChangedRegion& region, const StereoGeometry& geometry,
                                             const PlaneModel& table) {
  if (!region.found) return std::nullopt;
  const Eigen::Vector3d origin = geometry.world_from_left.translation();
  auto ray = [&](cv::Point2f px) {
    const Eigen::Vector2d n = geometry.left.PixelToNormalized({px.x, px.y});
    return Eigen::Vector3d(geometry.world_from_left.linear() * Eigen::Vector3d(n.x(), n.y(), 1.0)).normalized();
  };
  const Eigen::Vector3d up = table.normal.normalized();
  const Eigen::Vector3d down_ray = ray(region.foot);
  const double along = up.dot(down_ray);
  if (std::abs(along) < 1e-9) return std::nullopt;
  const double t = (table.offset - up.dot(origin)) / along;
  if (!(t > 0)) return std::nullopt;
  const Eigen::Vector3d foot = origin + t * down_ray;
  // The vertical plane through the foot, facing the camera.
  Eigen::Vector3d facing = foot - origin;
  facing -= up * up.dot(facing);
  if (facing.norm() < 1e-9) return foot;
  facing.normalize();
  const Eigen::Vector3d centre_ray = ray(region.centroid);
  const double c = facing.dot(centre_ray);
  if (!(c > 1e-9)) return foot;
  const Eigen::Vector3d centre = origin + (facing.dot(foot - origin) / c) * centre_ray;
  return up.dot(centre) >= table.offset ? centre : foot;
}

}  // namespace saccade
