#include "engine/hypotheses/parallax.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace saccade {

void ParallaxOptions::Check() const {
  if (downsample != 1 && downsample != 2 && downsample != 4)
    throw std::invalid_argument("parallax: downsample must be 1, 2 or 4");
  if (patch < 3 || patch % 2 == 0) throw std::invalid_argument("parallax: patch must be odd and >= 3");
  if (!(min_texture >= 0)) throw std::invalid_argument("parallax: min_texture must be >= 0");
  if (!(height_step > 0) || !(max_height >= min_height) || !(table_tolerance >= 0) || !(min_height > table_tolerance))
    throw std::invalid_argument("parallax: need height_step > 0, 0 <= table_tolerance < min_height <= max_height");
  if (!(margin >= 1)) throw std::invalid_argument("parallax: margin must be >= 1");
  if (opening < 1) throw std::invalid_argument("parallax: opening must be >= 1");
  if (!(interior_reach > 0)) throw std::invalid_argument("parallax: interior_reach must be > 0");
  if (!(object_radius > 0)) throw std::invalid_argument("parallax: object_radius must be > 0");
  if (!(min_above >= 0 && min_above <= 1)) throw std::invalid_argument("parallax: min_above in [0, 1]");
  if (!(search_radius >= 0)) throw std::invalid_argument("parallax: search_radius must be >= 0");
  if (min_area < 1) throw std::invalid_argument("parallax: min_area must be >= 1");
  if (!(max_fraction > 0 && max_fraction <= 1)) throw std::invalid_argument("parallax: max_fraction in (0, 1]");
}

namespace {

cv::Mat Grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat g;
  cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  return g;
}

// Each patch's deviations from its own mean, so that a brightness offset between the cameras
// does not count as a difference.
cv::Mat ZeroMean(const cv::Mat& grey_f, int patch) {
  cv::Mat mean;
  cv::blur(grey_f, mean, {patch, patch}, {-1, -1}, cv::BORDER_REPLICATE);
  return grey_f - mean;
}

}  // namespace

ParallaxSegment SegmentAbovePlane(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& stereo,
                                  const PlaneModel& table, const Eigen::Vector3d& fixation,
                                  const ParallaxOptions& options) {
  options.Check();
  if (left.empty() || right.empty()) throw std::invalid_argument("parallax: an empty image");
  if (left.type() != right.type() || left.depth() != CV_8U || (left.channels() != 1 && left.channels() != 3))
    throw std::invalid_argument("parallax: the images must both be 8-bit grey or BGR");
  if (left.cols != stereo.left.width() || left.rows != stereo.left.height() || right.cols != stereo.right.width() ||
      right.rows != stereo.right.height())
    throw std::invalid_argument("parallax: the images are not of the cameras' sizes");
  ParallaxSegment out;
  const int f = options.downsample;
  const cv::Size work(left.cols / f, left.rows / f);
  cv::Mat l8 = Grey(left), r8 = Grey(right);
  if (f > 1) {
    cv::resize(l8, l8, work, 0, 0, cv::INTER_AREA);
    cv::resize(r8, r8, {right.cols / f, right.rows / f}, 0, 0, cv::INTER_AREA);
  }
  // The table in the left camera's frame: n_l . x = d_l.
  const Eigen::Matrix3d r_wl = stereo.world_from_left.linear();
  const Eigen::Vector3d n_l = r_wl.transpose() * table.normal;
  const double d_l = table.offset - table.normal.dot(stereo.world_from_left.translation());
  const double half = 0.5 * (f - 1);
  // The left rays, once; then, for each height h of a plane parallel to the table, the right
  // image warped onto the left through that plane and each patch's cost (mean absolute difference,
  // brightness offset removed). The table's cost is the least over heights within
  // `table_tolerance`; the cost above it, the least over heights from `min_height` up.
  std::vector<Eigen::Vector3d> rays(static_cast<size_t>(work.area()));
  std::vector<double> along(rays.size());
  // Where the object may be: the pixels whose rays pass through the upright cylinder of
  // `object_radius` about the vertical line through the fixation, from the table to `max_height`.
  cv::Mat reach(work, CV_8U, cv::Scalar(0));
  const Eigen::Vector3d origin = stereo.world_from_left.translation();
  const Eigen::Vector3d up = table.normal;
  auto flat = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x - up.dot(x) * up; };
  const Eigen::Vector3d o_flat = flat(origin - fixation);
  const double o_height = up.dot(origin) - table.offset;
  for (int v = 0; v < work.height; ++v)
    for (int u = 0; u < work.width; ++u) {
      const size_t k = static_cast<size_t>(v * work.width + u);
      rays[k] = stereo.left.PixelToRay({f * u + half, f * v + half});
      along[k] = n_l.dot(rays[k]);
      const Eigen::Vector3d d = r_wl * rays[k];
      const Eigen::Vector3d d_flat = flat(d);
      // |o_flat + t d_flat|^2 <= R^2: t in [t0, t1]; then the heights there must meet [0, H].
      const double a = d_flat.squaredNorm(), b = 2 * o_flat.dot(d_flat),
                   c = o_flat.squaredNorm() - options.object_radius * options.object_radius;
      const double disc = b * b - 4 * a * c;
      if (a < 1e-12 || disc < 0) continue;
      const double t0 = std::max(0.0, (-b - std::sqrt(disc)) / (2 * a)), t1 = (-b + std::sqrt(disc)) / (2 * a);
      if (t1 <= t0) continue;
      const double h0 = o_height + t0 * up.dot(d), h1 = o_height + t1 * up.dot(d);
      if (std::max(h0, h1) >= 0 && std::min(h0, h1) <= options.max_height) reach.at<uint8_t>(v, u) = 255;
    }
  // The rays turned into the right camera's frame, once: a point at depth z is z * in_right + t.
  std::vector<Eigen::Vector3d> in_right(rays.size());
  const Eigen::Matrix3d r_rl = stereo.right_from_left.linear();
  const Eigen::Vector3d t_rl = stereo.right_from_left.translation();
  for (size_t k = 0; k < rays.size(); ++k) in_right[k] = r_rl * rays[k];
  const bool pinhole = !stereo.right.intrinsics().HasDistortion();
  const CameraIntrinsics& k_r = stereo.right.intrinsics();
  cv::Mat lf;
  l8.convertTo(lf, CV_32F);
  const cv::Mat zl = ZeroMean(lf, options.patch);
  cv::Mat texture;
  cv::blur(cv::abs(zl), texture, {options.patch, options.patch}, {-1, -1}, cv::BORDER_REPLICATE);
  const cv::Mat ones(r8.size(), CV_8U, cv::Scalar(255));
  const cv::Mat erode_kernel = cv::getStructuringElement(cv::MORPH_RECT, {options.patch, options.patch});
  const float kBig = 1e9f;
  cv::Mat cost_table(work, CV_32F, cv::Scalar(kBig)), cost_above(work, CV_32F, cv::Scalar(kBig)), valid;
  cv::Mat map_x(work, CV_32F), map_y(work, CV_32F), warped, wf, seen, cost;
  const int steps = static_cast<int>(std::floor(options.max_height / options.height_step)) + 1;
  for (int step = -1; step < steps; ++step) {
    const double h = step * options.height_step;
    const bool is_table = std::abs(h) <= options.table_tolerance + 1e-12;
    if (!is_table && h < options.min_height - 1e-12) continue;
    for (int v = 0; v < work.height; ++v) {
      auto* mx = map_x.ptr<float>(v);
      auto* my = map_y.ptr<float>(v);
      for (int u = 0; u < work.width; ++u) {
        const size_t k = static_cast<size_t>(v * work.width + u);
        mx[u] = my[u] = -1e6f;
        if (std::abs(along[k]) < 1e-9) continue;
        const double depth = (d_l + h) / along[k];
        if (depth <= 0) continue;  // the ray meets the plane behind the camera
        const Eigen::Vector3d x = depth * in_right[k] + t_rl;
        Eigen::Vector2d px;
        if (pinhole) {  // no distortion: the projection without its general path
          if (x.z() <= 1e-9) continue;
          px = {k_r.fx * x.x() / x.z() + k_r.cx, k_r.fy * x.y() / x.z() + k_r.cy};
        } else {
          const auto p = stereo.right.Project(x);
          if (!p) continue;
          px = *p;
        }
        mx[u] = static_cast<float>((px.x() - half) / f);
        my[u] = static_cast<float>((px.y() - half) / f);
      }
    }
    cv::remap(r8, warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::remap(ones, seen, map_x, map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::erode(seen, seen, erode_kernel);
    warped.convertTo(wf, CV_32F);
    cv::blur(cv::abs(zl - ZeroMean(wf, options.patch)), cost, {options.patch, options.patch}, {-1, -1},
             cv::BORDER_REPLICATE);
    cost.setTo(kBig, ~seen);
    if (is_table) {
      cost_table = cv::min(cost_table, cost);
      if (step == 0) valid = seen.clone();
    } else {
      cost_above = cv::min(cost_above, cost);
    }
  }
  // The table: a textured patch that it explains as well as any plane above it. Off the table,
  // surely: a textured patch that a plane above explains clearly better. The rest (untextured, or
  // as well explained either way) is unknown: an object's plain inside, or its foot.
  const cv::Mat textured = texture >= options.min_texture;
  const cv::Mat table_px = valid & textured & (cost_table <= cost_above);
  const cv::Mat above = valid & textured & (cost_above * options.margin < cost_table);
  cv::Mat candidate = valid & reach & ~table_px;
  if (options.opening > 1)
    cv::morphologyEx(candidate, candidate, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {options.opening, options.opening}));
  const int in_view = cv::countNonZero(valid);
  out.fraction_off_plane = in_view > 0 ? static_cast<double>(cv::countNonZero(above)) / in_view : 0;
  out.off_plane = above;
  cv::Mat labels;
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(candidate, labels, stats, centroids, 8, CV_32S);
  // Per region: its pixels surely off the table.
  std::vector<int> surely(static_cast<size_t>(n), 0);
  for (int v = 0; v < work.height; ++v) {
    const int* lab = labels.ptr<int>(v);
    const uint8_t* ab = above.ptr<uint8_t>(v);
    for (int u = 0; u < work.width; ++u)
      if (lab[u] > 0 && ab[u]) ++surely[static_cast<size_t>(lab[u])];
  }
  auto object_like = [&](int label) {
    const int area = stats.at<int>(label, cv::CC_STAT_AREA);
    return area * f * f >= options.min_area && surely[static_cast<size_t>(label)] >= options.min_above * area;
  };
  // The region at the fixation, else the nearest within the search radius that has parallax and
  // the size of an object (a speck of table texture nearer is passed over).
  const auto fixation_px = stereo.left.Project(stereo.world_from_left.inverse() * fixation);
  if (!fixation_px) {
    out.reason = "the fixation point is behind the left camera";
    return out;
  }
  const cv::Point2f at(static_cast<float>((fixation_px->x() - half) / f),
                       static_cast<float>((fixation_px->y() - half) / f));
  const double radius = options.search_radius / f;
  int best = 0, any = 0;
  double best_d2 = radius * radius, any_d2 = radius * radius;
  const int r = static_cast<int>(std::ceil(radius));
  for (int v = std::max(0, static_cast<int>(at.y) - r); v <= std::min(work.height - 1, static_cast<int>(at.y) + r);
       ++v) {
    const int* lab = labels.ptr<int>(v);
    for (int u = std::max(0, static_cast<int>(at.x) - r); u <= std::min(work.width - 1, static_cast<int>(at.x) + r);
         ++u) {
      if (lab[u] == 0) continue;
      const double d2 = (u - at.x) * (u - at.x) + (v - at.y) * (v - at.y);
      if (d2 <= any_d2) {
        any_d2 = d2;
        any = lab[u];
      }
      if (d2 <= best_d2 && object_like(lab[u])) {
        best_d2 = d2;
        best = lab[u];
      }
    }
  }
  if (best == 0) {
    if (any == 0) {
      out.reason = "nothing above the table near where the head looks";
    } else {
      const int area = stats.at<int>(any, cv::CC_STAT_AREA);
      out.reason =
          "no region near where the head looks has parallax against the table and an object's size "
          "(the nearest: " +
          std::to_string(area * f * f) + " px, " + std::to_string(surely[static_cast<size_t>(any)] * f * f) +
          " of them surely off the table)";
    }
    return out;
  }
  cv::Mat region = labels == best;
  // Unknown pixels far from any that is surely off the table are not the object (a plain wall
  // behind it, a table strip that the object hides from the right camera).
  {
    const int reach_px = std::max(1, static_cast<int>(std::lround(options.interior_reach / f)));
    cv::Mat near_above;
    cv::dilate(region & above, near_above,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * reach_px + 1, 2 * reach_px + 1}));
    region &= near_above;
  }
  // Fill the region's holes: what the border cannot reach without crossing it.
  {
    cv::Mat outside = region.clone();
    cv::copyMakeBorder(outside, outside, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::floodFill(outside, cv::Point(0, 0), cv::Scalar(255));
    region |= ~outside(cv::Rect(1, 1, work.width, work.height));
  }
  cv::resize(region, out.mask, left.size(), 0, 0, cv::INTER_NEAREST);
  out.area = cv::countNonZero(out.mask);
  out.box = cv::boundingRect(out.mask);
  if (out.area < options.min_area) {
    out.reason = "the region above the table where the head looks is too small (" + std::to_string(out.area) + " px)";
    return out;
  }
  if (out.area > options.max_fraction * left.cols * left.rows) {
    out.reason = "the region off the table plane covers " +
                 std::to_string(static_cast<int>(100.0 * out.area / (left.cols * left.rows))) +
                 "% of the view (no textured table, or the plane is wrong)";
    return out;
  }
  out.found = true;
  return out;
}

std::optional<Eigen::Vector3d> OnUprightPlane(const StereoGeometry& stereo, const Eigen::Vector3d& up,
                                              const Eigen::Vector3d& through, const cv::Point2d& pixel) {
  const Eigen::Vector3d n = up.normalized(), origin = stereo.world_from_left.translation();
  Eigen::Vector3d facing = origin - through;
  facing -= n.dot(facing) * n;
  if (facing.norm() < 1e-9) return std::nullopt;  // the camera straight above (or below) the point
  facing.normalize();
  const Eigen::Vector3d ray = stereo.world_from_left.linear() * stereo.left.PixelToRay({pixel.x, pixel.y});
  const double along = facing.dot(ray);
  if (std::abs(along) < 1e-9) return std::nullopt;
  const double t = facing.dot(through - origin) / along;
  if (t <= 0) return std::nullopt;
  return Eigen::Vector3d(origin + t * ray);
}

std::optional<Eigen::Vector3d> SegmentCentre(const ParallaxSegment& segment, const StereoGeometry& stereo,
                                             const Eigen::Vector3d& up, const Eigen::Vector3d& fixation) {
  if (!segment.found || segment.mask.empty()) return std::nullopt;
  const cv::Moments m = cv::moments(segment.mask, true);
  if (m.m00 <= 0) return std::nullopt;
  return OnUprightPlane(stereo, up, fixation, {m.m10 / m.m00, m.m01 / m.m00});
}

}  // namespace saccade
