#include "engine/validation/image_tracking.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core/utility.hpp>
#include <optional>
#include <stdexcept>

#include "engine/util/timing.h"

namespace saccade {

void ImageTrackingOptions::Check() const { CheckRanges(*this, "image tracking: "); }

namespace {

/// A patch's samples of an 8-bit grey image: at centre + offset for each of `offsets` (bilinear),
/// zero-mean; returns their norm, 0 when one falls outside the image.
double Patch(const cv::Mat& img, const Eigen::Vector2d& centre, const std::vector<Eigen::Vector2d>& offsets,
             std::vector<float>& out) {
  out.resize(offsets.size());
  double sum = 0;
  for (size_t k = 0; k < offsets.size(); ++k) {
    const double px = centre.x() + offsets[k].x(), py = centre.y() + offsets[k].y();
    const int x = static_cast<int>(std::floor(px)), y = static_cast<int>(std::floor(py));
    if (x < 0 || y < 0 || x + 1 >= img.cols || y + 1 >= img.rows) return 0;
    const float fx = static_cast<float>(px - x), fy = static_cast<float>(py - y);
    const uchar* r0 = img.ptr<uchar>(y) + x;
    const uchar* r1 = img.ptr<uchar>(y + 1) + x;
    out[k] = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
    sum += out[k];
  }
  const float mean = static_cast<float>(sum / static_cast<double>(out.size()));
  double norm2 = 0;
  for (float& v : out) {
    v -= mean;
    norm2 += static_cast<double>(v) * v;
  }
  return std::sqrt(norm2);
}

/// The offsets A (u, v) of a (2h+1)^2 patch.
std::vector<Eigen::Vector2d> Offsets(const Eigen::Matrix2d& a, int h) {
  std::vector<Eigen::Vector2d> out;
  for (int v = -h; v <= h; ++v)
    for (int u = -h; u <= h; ++u) out.push_back(a * Eigen::Vector2d(u, v));
  return out;
}

/// The motion's image of the pixel neighbourhood of a feature: where it lands in the left image
/// after the move, and the affine map of pixel offsets around it (the patch taken as
/// fronto-parallel to the camera before the move, at the feature's depth).
struct Prediction {
  Eigen::Vector2d pixel;
  Eigen::Matrix2d affine;
  Eigen::Vector3d in_after_camera;
};
std::optional<Prediction> Predict(const TrackedView& before, size_t i, const StereoGeometry& after,
                                  const Isometry3d& motion) {
  const FeatureCloud& cloud = *before.cloud;
  const Isometry3d after_from_before = after.world_from_left.inverse() * motion * before.geometry.world_from_left;
  const double depth = cloud.in_camera[i].z();
  const Eigen::Vector2d p(cloud.image[i].x, cloud.image[i].y);
  auto map = [&](const Eigen::Vector2d& q) -> std::optional<Eigen::Vector2d> {
    return after.left.Project(after_from_before * before.geometry.left.Unproject(q, depth));
  };
  const auto c = map(p), cu = map(p + Eigen::Vector2d(1, 0)), cv = map(p + Eigen::Vector2d(0, 1));
  if (!c || !cu || !cv) return std::nullopt;
  Prediction out;
  out.pixel = *c;
  out.affine.col(0) = *cu - *c;
  out.affine.col(1) = *cv - *c;
  out.in_after_camera = after_from_before * cloud.in_camera[i];
  return out;
}

/// The best position of the feature's patch within the search window around the prediction, by
/// ZNCC at whole-pixel steps, then at the half-pixel steps around the best one, and a parabola
/// through the peak along each axis; nothing when the peak is too low or not distinct (a
/// correlation 1.5 pixels or more from it comes within `min_peak_margin`).
std::optional<Eigen::Vector2d> SearchPatch(const cv::Mat& before_gray, const Eigen::Vector2d& before_px,
                                           const cv::Mat& after_gray, const Prediction& prediction,
                                           const ImageTrackingOptions& options) {
  thread_local std::vector<float> a, b;
  const int h = options.half_window;
  const double norm_a = Patch(before_gray, before_px, Offsets(Eigen::Matrix2d::Identity(), h), a);
  if (norm_a < 1e-3) return std::nullopt;
  const std::vector<Eigen::Vector2d> warped = Offsets(prediction.affine, h);
  auto zncc = [&](const Eigen::Vector2d& at) {
    const double norm_b = Patch(after_gray, at, warped, b);
    if (norm_b < 1e-3) return -2.0;
    double dot = 0;
    for (size_t k = 0; k < a.size(); ++k) dot += static_cast<double>(a[k]) * b[k];
    return dot / (norm_a * norm_b);
  };
  const int reach = static_cast<int>(std::floor(options.search_radius));
  const int side = 2 * reach + 1;
  thread_local std::vector<double> coarse;
  coarse.assign(static_cast<size_t>(side * side), -2);
  int best = 0;
  for (int k = 0; k < side * side; ++k) {
    coarse[static_cast<size_t>(k)] = zncc(prediction.pixel + Eigen::Vector2d(k % side - reach, k / side - reach));
    if (coarse[static_cast<size_t>(k)] > coarse[static_cast<size_t>(best)]) best = k;
  }
  const Eigen::Vector2d coarse_at(best % side - reach, best / side - reach);
  double second = -2;
  for (int k = 0; k < side * side; ++k)
    if ((Eigen::Vector2d(k % side - reach, k / side - reach) - coarse_at).norm() >= 1.5)
      second = std::max(second, coarse[static_cast<size_t>(k)]);
  // Half-pixel steps around the best whole-pixel position: a 3 x 3 grid.
  std::array<double, 9> fine{};
  int peak = 4;
  for (int k = 0; k < 9; ++k) {
    fine[static_cast<size_t>(k)] =
        k == 4 ? coarse[static_cast<size_t>(best)]
               : zncc(prediction.pixel + coarse_at + 0.5 * Eigen::Vector2d(k % 3 - 1, k / 3 - 1));
    if (fine[static_cast<size_t>(k)] > fine[static_cast<size_t>(peak)]) peak = k;
  }
  const double top = fine[static_cast<size_t>(peak)];
  if (top < options.min_zncc || top - second < options.min_peak_margin) return std::nullopt;
  Eigen::Vector2d at = coarse_at + 0.5 * Eigen::Vector2d(peak % 3 - 1, peak / 3 - 1);
  if (peak == 4) {
    // A parabola through the peak and its half-pixel neighbours, along each axis.
    auto vertex = [](double l, double c, double r) {
      const double denom = l - 2 * c + r;
      return denom < 0 ? std::clamp(0.5 * (l - r) / denom, -0.5, 0.5) : 0.0;
    };
    at += 0.5 * Eigen::Vector2d(vertex(fine[3], fine[4], fine[5]), vertex(fine[1], fine[4], fine[7]));
  }
  return prediction.pixel + at;
}

/// The point of `cloud` (from its point `first` on) nearest `p` in its left image when one lies
/// within `pixels` of it.
std::optional<size_t> Occupant(const FeatureCloud& cloud, const Eigen::Vector2d& p, double pixels, size_t first = 0) {
  std::optional<size_t> best;
  double best_d = pixels;
  for (size_t j = first; j < cloud.size(); ++j) {
    const double dx = cloud.image[j].x - p.x(), dy = cloud.image[j].y - p.y();
    // The squared distance rules out the far points cheaply (with a margin for rounding, so that
    // the decision stays std::hypot's).
    if (dx * dx + dy * dy > best_d * best_d * (1 + 1e-9)) continue;
    const double d = std::hypot(dx, dy);
    if (d < best_d) {
      best_d = d;
      best = j;
    }
  }
  return best;
}

}  // namespace

ImageTrackingReport FindAgainInImages(const TrackedView& before, const std::vector<int>& which,
                                      const StereoGeometry& after, FeatureCloud& after_cloud, const Isometry3d& motion,
                                      const StereoMatchOptions& stereo, const ImageTrackingOptions& options,
                                      const std::vector<bool>* unmatched) {
  options.Check();
  if (unmatched && unmatched->size() != after_cloud.size())
    throw std::invalid_argument("image tracking: the unmatched points do not cover the cloud after the move");
  const auto t0 = SteadyClock::now();
  ImageTrackingReport report;
  const FeatureCloud& cloud = *before.cloud;
  if (cloud.left_gray.empty() || after_cloud.left_gray.empty() || after_cloud.right_gray.empty()) return report;
  FeatureSet left, right;
  left.gray = after_cloud.left_gray;
  right.gray = after_cloud.right_gray;
  // Each feature on its own (in parallel), the results collected in order.
  struct Found {
    bool predicted = false, correlated = false;
    std::optional<StereoMatch> match;  // a new point
    std::optional<size_t> occupant;    // or the unmatched point of the cloud found there
  };
  std::vector<Found> found(which.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(which.size())), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k) {
      const size_t i = static_cast<size_t>(which[static_cast<size_t>(k)]);
      Found& f = found[static_cast<size_t>(k)];
      const auto prediction = Predict(before, i, after, motion);
      if (!prediction) continue;
      // A point of the cloud already there: the search may only show that it is this feature.
      const std::optional<size_t> occupant = Occupant(after_cloud, prediction->pixel, options.min_free_pixels);
      if (occupant && (!unmatched || !(*unmatched)[*occupant])) continue;
      f.predicted = true;
      const auto at = SearchPatch(cloud.left_gray, {cloud.image[i].x, cloud.image[i].y}, after_cloud.left_gray,
                                  *prediction, options);
      if (!at) continue;
      f.correlated = true;
      if (occupant) {
        const cv::Point2f q = after_cloud.image[*occupant];
        if (std::hypot(q.x - at->x(), q.y - at->y()) < options.min_free_pixels &&
            (after_cloud.in_camera[*occupant] - prediction->in_after_camera).norm() <= options.radius)
          f.occupant = occupant;
        continue;
      }
      // The line search spans the depths the gate admits and 0.2 % of the depth more either way:
      // the triangulated depth's own error grows with the depth, and the gate decides after it.
      const double depth = prediction->in_after_camera.z();
      const double reach = options.radius + 0.002 * depth;
      if (depth - reach <= stereo.min_depth) continue;
      auto m = MatchAlongLine(left, right, cv::Point2f(static_cast<float>(at->x()), static_cast<float>(at->y())), after,
                              depth - reach, depth + reach, stereo);
      if (m && (m->point_in_left - prediction->in_after_camera).norm() <= options.radius) f.match = m;
    }
  });
  const size_t existing = after_cloud.size();
  std::vector<bool> occupant_taken(existing, false);
  for (size_t k = 0; k < found.size(); ++k) {
    report.looked_for += found[k].predicted;
    report.correlated += found[k].correlated;
    if (found[k].occupant) {
      // One feature per point of the cloud: the first found there keeps it.
      if (occupant_taken[*found[k].occupant]) continue;
      occupant_taken[*found[k].occupant] = true;
      report.matches.push_back({which[k], static_cast<int>(*found[k].occupant), 0.0f});
      ++report.at_existing_points;
      continue;
    }
    if (!found[k].match) continue;
    const StereoMatch& m = *found[k].match;
    // Two features found at one place are one point of the view: the first keeps it.
    if (Occupant(after_cloud, {m.left_px.x, m.left_px.y}, options.min_free_pixels, existing)) continue;
    const int added = static_cast<int>(after_cloud.size());
    after_cloud.world.push_back(m.point_in_world);
    after_cloud.in_camera.push_back(m.point_in_left);
    after_cloud.image.push_back(m.left_px);
    after_cloud.descriptors.push_back(cloud.descriptors.row(which[k]));
    report.matches.push_back({which[k], added, 0.0f});
  }
  report.found = static_cast<int>(report.matches.size());
  report.ms = MsSince(t0);
  return report;
}

namespace {

/// The points of one side of a move that neither the report's confirmed features nor its
/// candidates hold.
std::vector<bool> Unmatched(const ValidationReport& report, size_t size, int FeatureMatch::*side) {
  std::vector<bool> out(size, true);
  for (const auto* matches : {&report.confirmed, &report.candidates})
    for (const FeatureMatch& m : *matches) out[static_cast<size_t>(m.*side)] = false;
  return out;
}
std::vector<bool> UnmatchedAfter(const ValidationReport& report, size_t size) {
  return Unmatched(report, size, &FeatureMatch::after);
}
std::vector<bool> UnmatchedBefore(const ValidationReport& report, size_t size) {
  return Unmatched(report, size, &FeatureMatch::before);
}

}  // namespace

ImageTrackingReport ConfirmFoundAgain(const TrackedView& before, const std::vector<int>& hypothesis,
                                      const StereoGeometry& after, FeatureCloud& after_cloud,
                                      const StereoMatchOptions& stereo, const ImageTrackingOptions& options,
                                      ValidationReport& report) {
  const std::vector<bool> unmatched_before = UnmatchedBefore(report, before.cloud->size());
  std::vector<int> lost;
  for (int i : hypothesis)
    if (unmatched_before[static_cast<size_t>(i)]) lost.push_back(i);
  const std::vector<bool> unmatched = UnmatchedAfter(report, after_cloud.size());
  ImageTrackingReport found =
      FindAgainInImages(before, lost, after, after_cloud, report.motion, stereo, options, &unmatched);
  report.confirmed.insert(report.confirmed.end(), found.matches.begin(), found.matches.end());
  return found;
}

ImageTrackingReport ConfirmFoundBefore(const TrackedView& after, const StereoGeometry& before,
                                       FeatureCloud& before_cloud, const StereoMatchOptions& stereo,
                                       const ImageTrackingOptions& options, ValidationReport& report) {
  const FeatureCloud& after_cloud = *after.cloud;
  const std::vector<bool> unmatched_after = UnmatchedAfter(report, after_cloud.size());
  const double r2 = options.backward_radius * options.backward_radius;
  std::vector<int> near;
  for (size_t i = 0; i < after_cloud.size(); ++i) {
    if (!unmatched_after[i]) continue;
    for (const FeatureMatch& m : report.confirmed) {
      if ((after_cloud.world[i] - after_cloud.world[static_cast<size_t>(m.after)]).squaredNorm() <= r2) {
        near.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  const std::vector<bool> unmatched = UnmatchedBefore(report, before_cloud.size());
  ImageTrackingReport found =
      FindAgainInImages(after, near, before, before_cloud, report.motion.inverse(), stereo, options, &unmatched);
  for (FeatureMatch& m : found.matches) std::swap(m.before, m.after);
  report.confirmed.insert(report.confirmed.end(), found.matches.begin(), found.matches.end());
  return found;
}

}  // namespace saccade
