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
  CheckRanges(*this, "parallax: ");
  if (!(max_height >= min_height) || !(min_height > table_tolerance))
    throw std::invalid_argument("parallax: need height_step > 0, 0 <= table_tolerance < min_height <= max_height");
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

namespace {

void CheckInputs(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& stereo) {
  if (left.empty() || right.empty()) throw std::invalid_argument("parallax: an empty image");
  if (left.type() != right.type() || left.depth() != CV_8U || (left.channels() != 1 && left.channels() != 3))
    throw std::invalid_argument("parallax: the images must both be 8-bit grey or BGR");
  if (left.cols != stereo.left.width() || left.rows != stereo.left.height() || right.cols != stereo.right.width() ||
      right.rows != stereo.right.height())
    throw std::invalid_argument("parallax: the images are not of the cameras' sizes");
}

/// The pair at the working resolution (shrunk by `f`), grey.
struct WorkPair {
  int f = 1;
  double half = 0;  ///< a working pixel's centre, in full-resolution pixels from its corner
  cv::Size size;
  cv::Mat left, right;  ///< CV_8U
};

WorkPair Shrink(const cv::Mat& left, const cv::Mat& right, int f) {
  WorkPair w;
  w.f = f;
  w.half = 0.5 * (f - 1);
  w.size = cv::Size(left.cols / f, left.rows / f);
  w.left = Grey(left);
  w.right = Grey(right);
  if (f > 1) {
    cv::resize(w.left, w.left, w.size, 0, 0, cv::INTER_AREA);
    cv::resize(w.right, w.right, {right.cols / f, right.rows / f}, 0, 0, cv::INTER_AREA);
  }
  return w;
}

/// The left rays of the working pixels, once: their directions (left frame), their component along
/// the table's normal (n_l . ray, the table being n_l . x = d_l in the left frame) and turned into
/// the right camera's frame (a point at depth z is z * in_right + t).
struct Rays {
  std::vector<Eigen::Vector3d> left, in_right;
  std::vector<double> along;
  double d_l = 0;
};

Rays LeftRays(const StereoGeometry& stereo, const PlaneModel& table, const WorkPair& w) {
  const Eigen::Matrix3d r_wl = stereo.world_from_left.linear();
  const Eigen::Vector3d n_l = r_wl.transpose() * table.normal;
  Rays r;
  r.d_l = table.offset - table.normal.dot(stereo.world_from_left.translation());
  r.left.resize(static_cast<size_t>(w.size.area()));
  r.along.resize(r.left.size());
  r.in_right.resize(r.left.size());
  const Eigen::Matrix3d r_rl = stereo.right_from_left.linear();
  for (int v = 0; v < w.size.height; ++v)
    for (int u = 0; u < w.size.width; ++u) {
      const size_t k = static_cast<size_t>(v * w.size.width + u);
      r.left[k] = stereo.left.PixelToRay({w.f * u + w.half, w.f * v + w.half});
      r.along[k] = n_l.dot(r.left[k]);
      r.in_right[k] = r_rl * r.left[k];
    }
  return r;
}

/// Where the object may be: the pixels whose rays pass through the upright cylinder of
/// `object_radius` about the vertical line through the fixation, from the table to `max_height`.
cv::Mat ObjectReach(const StereoGeometry& stereo, const PlaneModel& table, const Eigen::Vector3d& fixation,
                    const Rays& rays, const WorkPair& w, const ParallaxOptions& options) {
  cv::Mat reach(w.size, CV_8U, cv::Scalar(0));
  const Eigen::Matrix3d r_wl = stereo.world_from_left.linear();
  const Eigen::Vector3d origin = stereo.world_from_left.translation();
  const Eigen::Vector3d up = table.normal;
  auto flat = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d { return x - up.dot(x) * up; };
  const Eigen::Vector3d o_flat = flat(origin - fixation);
  const double o_height = up.dot(origin) - table.offset;
  for (int v = 0; v < w.size.height; ++v)
    for (int u = 0; u < w.size.width; ++u) {
      const Eigen::Vector3d d = r_wl * rays.left[static_cast<size_t>(v * w.size.width + u)];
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
  return reach;
}

/// Where each working pixel's ray meets the plane `h` above the table, in the right image
/// (working pixels; -1e6 where it does not).
void WarpMaps(const StereoGeometry& stereo, const Rays& rays, const WorkPair& w, double h, cv::Mat& map_x,
              cv::Mat& map_y) {
  const bool pinhole = !stereo.right.intrinsics().HasDistortion();
  const CameraIntrinsics& k_r = stereo.right.intrinsics();
  const Eigen::Vector3d t_rl = stereo.right_from_left.translation();
  for (int v = 0; v < w.size.height; ++v) {
    auto* mx = map_x.ptr<float>(v);
    auto* my = map_y.ptr<float>(v);
    for (int u = 0; u < w.size.width; ++u) {
      const size_t k = static_cast<size_t>(v * w.size.width + u);
      mx[u] = my[u] = -1e6f;
      if (std::abs(rays.along[k]) < 1e-9) continue;
      const double depth = (rays.d_l + h) / rays.along[k];
      if (depth <= 0) continue;  // the ray meets the plane behind the camera
      const Eigen::Vector3d x = depth * rays.in_right[k] + t_rl;
      Eigen::Vector2d px;
      if (pinhole) {  // no distortion: the projection without its general path
        if (x.z() <= 1e-9) continue;
        px = {k_r.fx * x.x() / x.z() + k_r.cx, k_r.fy * x.y() / x.z() + k_r.cy};
      } else {
        const auto p = stereo.right.Project(x);
        if (!p) continue;
        px = *p;
      }
      mx[u] = static_cast<float>((px.x() - w.half) / w.f);
      my[u] = static_cast<float>((px.y() - w.half) / w.f);
    }
  }
}

/// Each patch's cost (mean absolute difference, brightness offset removed) of the right image
/// warped onto the left through planes parallel to the table: the table's is the least over
/// heights within `table_tolerance`, the cost above it the least over heights from `min_height` up.
struct PlaneCosts {
  cv::Mat table, above;  ///< CV_32F
  cv::Mat valid;         ///< CV_8U: seen by the right camera through the table
  cv::Mat texture;       ///< CV_32F: the left patch's mean absolute deviation
};

PlaneCosts SweepPlanes(const StereoGeometry& stereo, const Rays& rays, const WorkPair& w,
                       const ParallaxOptions& options) {
  cv::Mat lf;
  w.left.convertTo(lf, CV_32F);
  const cv::Mat zl = ZeroMean(lf, options.patch);
  PlaneCosts out;
  cv::blur(cv::abs(zl), out.texture, {options.patch, options.patch}, {-1, -1}, cv::BORDER_REPLICATE);
  const cv::Mat ones(w.right.size(), CV_8U, cv::Scalar(255));
  const cv::Mat erode_kernel = cv::getStructuringElement(cv::MORPH_RECT, {options.patch, options.patch});
  const float kBig = 1e9f;
  out.table = cv::Mat(w.size, CV_32F, cv::Scalar(kBig));
  out.above = cv::Mat(w.size, CV_32F, cv::Scalar(kBig));
  cv::Mat map_x(w.size, CV_32F), map_y(w.size, CV_32F), warped, wf, seen, cost;
  const int steps = static_cast<int>(std::floor(options.max_height / options.height_step)) + 1;
  for (int step = -1; step < steps; ++step) {
    const double h = step * options.height_step;
    const bool is_table = std::abs(h) <= options.table_tolerance + 1e-12;
    if (!is_table && h < options.min_height - 1e-12) continue;
    WarpMaps(stereo, rays, w, h, map_x, map_y);
    cv::remap(w.right, warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::remap(ones, seen, map_x, map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::erode(seen, seen, erode_kernel);
    warped.convertTo(wf, CV_32F);
    cv::blur(cv::abs(zl - ZeroMean(wf, options.patch)), cost, {options.patch, options.patch}, {-1, -1},
             cv::BORDER_REPLICATE);
    cost.setTo(kBig, ~seen);
    if (is_table) {
      out.table = cv::min(out.table, cost);
      if (step == 0) out.valid = seen.clone();
    } else {
      out.above = cv::min(out.above, cost);
    }
  }
  return out;
}

/// Each working pixel against the table: `table` where a textured patch is explained by the table
/// as well as by any plane above it, `above` where a plane above explains it clearly better; the
/// rest (untextured, or as well explained either way) is neither.
struct PixelClasses {
  cv::Mat table, above;  ///< CV_8U
};

PixelClasses Classify(const PlaneCosts& costs, const ParallaxOptions& options) {
  const cv::Mat textured = costs.texture >= options.min_texture;
  return {costs.valid & textured & (costs.table <= costs.above),
          costs.valid & textured & (costs.above * options.margin < costs.table)};
}

/// The candidate regions (connected, off the table, where the object may be) and, per region, its
/// pixels surely off the table.
struct Regions {
  cv::Mat labels, stats;
  std::vector<int> surely;
};

Regions CandidateRegions(const cv::Mat& candidate, const cv::Mat& above) {
  Regions r;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(candidate, r.labels, r.stats, centroids, 8, CV_32S);
  r.surely.assign(static_cast<size_t>(n), 0);
  for (int v = 0; v < r.labels.rows; ++v) {
    const int* lab = r.labels.ptr<int>(v);
    const uint8_t* ab = above.ptr<uint8_t>(v);
    for (int u = 0; u < r.labels.cols; ++u)
      if (lab[u] > 0 && ab[u]) ++r.surely[static_cast<size_t>(lab[u])];
  }
  return r;
}

/// The region at the fixation `at` (working pixels), else the nearest within the search radius
/// that has parallax and the size of an object (a speck of table texture nearer is passed over):
/// its label, or 0 with the reason.
int RegionAtFixation(const Regions& regions, const cv::Point2f& at, int f, const ParallaxOptions& options,
                     std::string* reason) {
  auto object_like = [&](int label) {
    const int area = regions.stats.at<int>(label, cv::CC_STAT_AREA);
    return area * f * f >= options.min_area && regions.surely[static_cast<size_t>(label)] >= options.min_above * area;
  };
  const double radius = options.search_radius / f;
  int best = 0, any = 0;
  double best_d2 = radius * radius, any_d2 = radius * radius;
  const int r = static_cast<int>(std::ceil(radius));
  const cv::Mat& labels = regions.labels;
  for (int v = std::max(0, static_cast<int>(at.y) - r); v <= std::min(labels.rows - 1, static_cast<int>(at.y) + r);
       ++v) {
    const int* lab = labels.ptr<int>(v);
    for (int u = std::max(0, static_cast<int>(at.x) - r); u <= std::min(labels.cols - 1, static_cast<int>(at.x) + r);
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
  if (best != 0) return best;
  if (any == 0) {
    *reason = "nothing above the table near where the head looks";
  } else {
    const int area = regions.stats.at<int>(any, cv::CC_STAT_AREA);
    *reason =
        "no region near where the head looks has parallax against the table and an object's size "
        "(the nearest: " +
        std::to_string(area * f * f) + " px, " + std::to_string(regions.surely[static_cast<size_t>(any)] * f * f) +
        " of them surely off the table)";
  }
  return 0;
}

/// The region without the unknown pixels far from any surely off the table (a plain wall behind
/// it, a table strip that the object hides from the right camera), its holes filled (what the
/// border cannot reach without crossing it).
cv::Mat CleanRegion(cv::Mat region, const cv::Mat& above, int f, const ParallaxOptions& options) {
  const int reach_px = std::max(1, static_cast<int>(std::lround(options.interior_reach / f)));
  cv::Mat near_above;
  cv::dilate(region & above, near_above,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * reach_px + 1, 2 * reach_px + 1}));
  region &= near_above;
  cv::Mat outside = region.clone();
  cv::copyMakeBorder(outside, outside, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::floodFill(outside, cv::Point(0, 0), cv::Scalar(255));
  region |= ~outside(cv::Rect(1, 1, region.cols, region.rows));
  return region;
}

}  // namespace

ParallaxSegment SegmentAbovePlane(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& stereo,
                                  const PlaneModel& table, const Eigen::Vector3d& fixation,
                                  const ParallaxOptions& options) {
  options.Check();
  CheckInputs(left, right, stereo);
  ParallaxSegment out;
  const WorkPair w = Shrink(left, right, options.downsample);
  const Rays rays = LeftRays(stereo, table, w);
  const cv::Mat reach = ObjectReach(stereo, table, fixation, rays, w, options);
  const PlaneCosts costs = SweepPlanes(stereo, rays, w, options);
  // The table: a textured patch that it explains as well as any plane above it. Off the table,
  // surely: a textured patch that a plane above explains clearly better. The rest (untextured, or
  // as well explained either way) is unknown: an object's plain inside, or its foot.
  const PixelClasses classes = Classify(costs, options);
  const cv::Mat& above = classes.above;
  cv::Mat candidate = costs.valid & reach & ~classes.table;
  if (options.opening > 1)
    cv::morphologyEx(candidate, candidate, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {options.opening, options.opening}));
  const int in_view = cv::countNonZero(costs.valid);
  out.fraction_off_plane = in_view > 0 ? static_cast<double>(cv::countNonZero(above)) / in_view : 0;
  out.off_plane = above;
  const Regions regions = CandidateRegions(candidate, above);
  const auto fixation_px = stereo.left.Project(stereo.world_from_left.inverse() * fixation);
  if (!fixation_px) {
    out.reason = "the fixation point is behind the left camera";
    return out;
  }
  const cv::Point2f at(static_cast<float>((fixation_px->x() - w.half) / w.f),
                       static_cast<float>((fixation_px->y() - w.half) / w.f));
  const int best = RegionAtFixation(regions, at, w.f, options, &out.reason);
  if (best == 0) return out;
  cv::resize(CleanRegion(regions.labels == best, above, w.f, options), out.mask, left.size(), 0, 0, cv::INTER_NEAREST);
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

TableParallax AgainstTable(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& stereo,
                           const PlaneModel& table, const ParallaxOptions& options) {
  options.Check();
  CheckInputs(left, right, stereo);
  const WorkPair w = Shrink(left, right, options.downsample);
  const PixelClasses classes = Classify(SweepPlanes(stereo, LeftRays(stereo, table, w), w, options), options);
  TableParallax out;
  cv::resize(classes.table, out.table, left.size(), 0, 0, cv::INTER_NEAREST);
  cv::resize(classes.above, out.above, left.size(), 0, 0, cv::INTER_NEAREST);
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
