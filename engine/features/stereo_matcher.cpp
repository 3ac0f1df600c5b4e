#include "engine/features/stereo_matcher.h"
#include "engine/util/timing.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <unordered_map>

namespace saccade {
namespace {

float DescriptorDistance(const float* a, const float* b) {
  float sum = 0;
  for (int k = 0; k < 128; ++k) {
    const float d = a[k] - b[k];
    sum += d * d;
  }
  return std::sqrt(sum);
}

/// Bilinear samples of the (2h+1)^2 window of `gray` (8-bit) centred at `centre`, row by row
/// (as cv::getRectSubPix, without its allocations); false when the window comes within 2 pixels
/// of the border.
bool SamplePatch(const cv::Mat& gray, cv::Point2f centre, int h, float* out) {
  const float margin = static_cast<float>(h + 2);
  if (centre.x < margin || centre.y < margin || centre.x > gray.cols - 1 - margin ||
      centre.y > gray.rows - 1 - margin) {
    return false;
  }
  const float x0 = centre.x - static_cast<float>(h), y0 = centre.y - static_cast<float>(h);
  const int ix = static_cast<int>(std::floor(x0)), iy = static_cast<int>(std::floor(y0));
  const float fx = x0 - static_cast<float>(ix), fy = y0 - static_cast<float>(iy);
  const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
  const int n = 2 * h + 1;
  for (int v = 0; v < n; ++v) {
    const uchar* r0 = gray.ptr<uchar>(iy + v) + ix;
    const uchar* r1 = gray.ptr<uchar>(iy + v + 1) + ix;
    for (int u = 0; u < n; ++u) *out++ = w00 * r0[u] + w01 * r0[u + 1] + w10 * r1[u] + w11 * r1[u + 1];
  }
  return true;
}

/// A patch to correlate with many others (zero-mean normalised cross-correlation): its samples
/// less their mean and their spread, computed once.
class CorrelationPatch {
 public:
  CorrelationPatch(const float* a, int n) : centred_(static_cast<size_t>(n)) {
    double ma = 0;
    for (int k = 0; k < n; ++k) ma += a[k];
    ma /= n;
    double va = 0;
    for (int k = 0; k < n; ++k) {
      centred_[static_cast<size_t>(k)] = a[k] - ma;
      va += (a[k] - ma) * (a[k] - ma);
    }
    spread_ = std::sqrt(va / n);
  }
  /// The ZNCC with the n samples of `b`; -1 when either is flat.
  double With(const float* b) const {
    const auto n = static_cast<int>(centred_.size());
    double mb = 0;
    for (int k = 0; k < n; ++k) mb += b[k];
    mb /= n;
    double vb = 0, cov = 0;
    for (int k = 0; k < n; ++k) {
      vb += (b[k] - mb) * (b[k] - mb);
      cov += centred_[static_cast<size_t>(k)] * (b[k] - mb);
    }
    const double sb = std::sqrt(vb / n);
    if (spread_ < 1e-3 || sb < 1e-3) return -1.0;
    return cov / (n * spread_ * sb);
  }

 private:
  std::vector<double> centred_;
  double spread_ = 0;
};

/// The offset (pixels, along the epipolar direction) in [-range, range] at which one half of the
/// left image's window best matches the right image, by ZNCC at half-pixel steps, its correlation
/// `zncc`, and `margin`, how much that best correlation exceeds the best one at least
/// `peak_distance` pixels away from it.
struct HalfPatch {
  double offset = 0, zncc = -2, margin = 0;
};

/// The samples of the depth-edge check around one match, each taken once for both ways of
/// splitting the window: the left image's (2h+1)^2 window at pixels (u, v) (u along the epipolar
/// direction `dir`, v across it), and the right image along the line at half-pixel steps (the
/// shifted windows overlap: u + s for every window column u and shift s, at every row v).
class EdgeWindow {
 public:
  EdgeWindow(const cv::Mat& left, cv::Point2f pl, const cv::Mat& right, cv::Point2f pr, cv::Point2f dir, int h,
             double range)
      : h_(h), steps_(static_cast<int>(std::lround(range / 0.5))), reach_(2 * h + steps_), width_(2 * reach_ + 1) {
    const cv::Point2f across(-dir.y, dir.x);
    const int side = 2 * h + 1;
    left_.resize(static_cast<size_t>(side * side));
    right_.resize(static_cast<size_t>(width_ * side));
    for (int v = -h; v <= h; ++v) {
      for (int u = -h; u <= h; ++u)
        left_[static_cast<size_t>((v + h) * side + u + h)] =
            Sample(left, pl + static_cast<float>(u) * dir + static_cast<float>(v) * across);
      for (int iu = -reach_; iu <= reach_; ++iu)
        right_[static_cast<size_t>((v + h) * width_ + iu + reach_)] =
            Sample(right, pr + 0.5f * static_cast<float>(iu) * dir + static_cast<float>(v) * across);
    }
  }

  /// Both halves of the window: half 0 has side * v > 0 with side = +1 when `split_across`, else
  /// side * u > 0, and half 1 the same with side = -1.
  std::array<HalfPatch, 2> Offsets(bool split_across, double peak_distance) const {
    std::array<HalfPatch, 2> out;
    for (size_t half = 0; half < 2; ++half) out[half] = Offsets(split_across, half == 0 ? 1 : -1, peak_distance);
    return out;
  }

 private:
  /// Bilinear sample of an 8-bit image; -1 outside it.
  static float Sample(const cv::Mat& img, cv::Point2f p) {
    const int x = static_cast<int>(std::floor(p.x)), y = static_cast<int>(std::floor(p.y));
    if (x < 0 || y < 0 || x + 1 >= img.cols || y + 1 >= img.rows) return -1.0f;
    const float fx = p.x - static_cast<float>(x), fy = p.y - static_cast<float>(y);
    const uchar* r0 = img.ptr<uchar>(y);
    const uchar* r1 = img.ptr<uchar>(y + 1);
    return (1 - fy) * ((1 - fx) * r0[x] + fx * r0[x + 1]) + fy * ((1 - fx) * r1[x] + fx * r1[x + 1]);
  }

  HalfPatch Offsets(bool split_across, int sign, double peak_distance) const {
    // The half's pixels: their left samples less their mean, and where their right samples start.
    thread_local std::vector<double> a;
    thread_local std::vector<int> first;
    a.clear();
    first.clear();
    const int side = 2 * h_ + 1;
    double ma = 0;
    for (int v = -h_; v <= h_; ++v) {
      for (int u = -h_; u <= h_; ++u) {
        if ((split_across ? v : u) * sign <= 0) continue;
        const float x = left_[static_cast<size_t>((v + h_) * side + u + h_)];
        a.push_back(x);
        ma += x;
        first.push_back((v + h_) * width_ + 2 * u + reach_);
      }
    }
    const auto n = static_cast<double>(a.size());
    ma /= n;
    double va = 0;
    for (double& x : a) {
      va += (x - ma) * (x - ma);
      x -= ma;
    }
    HalfPatch out;
    thread_local std::vector<double> profile;  // ZNCC per shift; below -2 where the window leaves the image
    profile.resize(static_cast<size_t>(2 * steps_ + 1));
    for (int k = -steps_; k <= steps_; ++k) {
      double& z = profile[static_cast<size_t>(k + steps_)];
      z = -3;
      double mb = 0;
      bool inside = true;
      for (int start : first) {
        const float b = right_[static_cast<size_t>(start + k)];
        inside = inside && b >= 0;
        mb += b;
      }
      if (!inside) continue;
      mb /= n;
      double vb = 0, cov = 0;
      for (size_t q = 0; q < first.size(); ++q) {
        const double d = right_[static_cast<size_t>(first[q] + k)] - mb;
        vb += d * d;
        cov += a[q] * d;
      }
      z = va > 1e-6 && vb > 1e-6 ? cov / std::sqrt(va * vb) : -1;
      if (z > out.zncc) {
        out.zncc = z;
        out.offset = 0.5 * k;
      }
    }
    double second = -2;
    for (int k = -steps_; k <= steps_; ++k) {
      const double z = profile[static_cast<size_t>(k + steps_)];
      if (z >= -2 && std::abs(0.5 * k - out.offset) >= peak_distance) second = std::max(second, z);
    }
    out.margin = out.zncc - second;
    return out;
  }

  int h_, steps_, reach_, width_;
  std::vector<float> left_, right_;
};

}  // namespace

void StereoMatchOptions::Check() const {
  CheckRanges(*this, "stereo matching: ");
  if (!(max_depth > min_depth)) throw std::invalid_argument("stereo matching: need 0 < min_depth < max_depth");
}

namespace {

void CheckImageSizes(const FeatureSet& left, const FeatureSet& right, const StereoGeometry& g) {
  const CameraIntrinsics& kr = g.right.intrinsics();
  const CameraIntrinsics& kl = g.left.intrinsics();
  if (left.gray.cols != kl.width || left.gray.rows != kl.height || right.gray.cols != kr.width ||
      right.gray.rows != kr.height) {
    throw std::invalid_argument("stereo matching: image size " + std::to_string(left.gray.cols) + "x" +
                                std::to_string(left.gray.rows) + " / " + std::to_string(right.gray.cols) + "x" +
                                std::to_string(right.gray.rows) + " does not fit the calibration (" +
                                std::to_string(kl.width) + "x" + std::to_string(kl.height) + ")");
  }
}

/// Undistorted positions: normalised in the left image, undistorted pixels in the right one (and
/// the right points sorted by row, to find those near an epipolar segment).
struct Undistorted {
  std::vector<Eigen::Vector2d> left_n, right_u;
  std::vector<int> by_y;         ///< right points by undistorted row
  std::vector<double> sorted_y;  ///< their rows
};

Undistorted Undistort(const FeatureSet& left, const FeatureSet& right, const StereoGeometry& g) {
  const CameraIntrinsics& kr = g.right.intrinsics();
  Undistorted u;
  u.left_n.resize(left.keypoints.size());
  for (size_t i = 0; i < left.keypoints.size(); ++i)
    u.left_n[i] = g.left.PixelToNormalized({left.keypoints[i].pt.x, left.keypoints[i].pt.y});
  u.right_u.resize(right.keypoints.size());
  for (size_t j = 0; j < right.keypoints.size(); ++j) {
    const Eigen::Vector2d n = g.right.PixelToNormalized({right.keypoints[j].pt.x, right.keypoints[j].pt.y});
    u.right_u[j] = {kr.fx * n.x() + kr.cx, kr.fy * n.y() + kr.cy};
  }
  u.by_y.resize(right.keypoints.size());
  std::iota(u.by_y.begin(), u.by_y.end(), 0);
  std::sort(u.by_y.begin(), u.by_y.end(), [&](int a, int b) { return u.right_u[a].y() < u.right_u[b].y(); });
  u.sorted_y.resize(u.by_y.size());
  for (size_t k = 0; k < u.by_y.size(); ++k) u.sorted_y[k] = u.right_u[static_cast<size_t>(u.by_y[k])].y();
  return u;
}

/// Where the right camera sees a point of the left camera's frame, in undistorted pixels (the
/// point in front of it).
Eigen::Vector2d UndistortedRight(const StereoGeometry& g, const Eigen::Vector3d& p_left) {
  const CameraIntrinsics& kr = g.right.intrinsics();
  const Eigen::Vector3d p = g.right_from_left * p_left;
  return {kr.fx * p.x() / p.z() + kr.cx, kr.fy * p.y() / p.z() + kr.cy};
}

/// A left point's best and second-best right candidates along its epipolar segment.
struct Best {
  int index = -1;
  float d1 = std::numeric_limits<float>::max(), d2 = std::numeric_limits<float>::max();
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  // epipolar direction in the right image
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();      // a point of the epipolar line (undistorted)
};

/// Per right point, the best descriptor distance of a left point and which (for the mutual check).
struct RightBest {
  std::vector<float> distance;
  std::vector<int> left;
};

/// The search of left point `i` along its epipolar segment of depths [min, max] (clipped in front
/// of the right camera); false when it has no candidate.
bool SearchSegment(size_t i, const FeatureSet& left, const FeatureSet& right, const StereoGeometry& g,
                   const Undistorted& u, const StereoMatchOptions& options, Best& bi, RightBest& right_best) {
  const Eigen::Vector3d ray(u.left_n[i].x(), u.left_n[i].y(), 1.0);
  double near_d = options.min_depth, far_d = options.max_depth;
  if ((g.right_from_left * (ray * near_d)).z() <= 1e-6) return false;
  while ((g.right_from_left * (ray * far_d)).z() <= 1e-6 && far_d > near_d) far_d *= 0.5;
  const Eigen::Vector2d a = UndistortedRight(g, ray * near_d), b = UndistortedRight(g, ray * far_d);
  const Eigen::Vector2d ab = b - a;
  const double len = ab.norm();
  const Eigen::Vector2d dir = len > 1e-9 ? Eigen::Vector2d(ab / len) : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d normal(-dir.y(), dir.x());
  const double ylo = std::min(a.y(), b.y()) - options.epipolar_band,
               yhi = std::max(a.y(), b.y()) + options.epipolar_band;
  const auto lo = std::lower_bound(u.sorted_y.begin(), u.sorted_y.end(), ylo);
  const auto hi = std::upper_bound(u.sorted_y.begin(), u.sorted_y.end(), yhi);
  bi.direction = dir;
  bi.origin = a;
  bool any = false;
  const float* dl = left.descriptors.ptr<float>(static_cast<int>(i));
  for (auto it = lo; it != hi; ++it) {
    const int j = u.by_y[static_cast<size_t>(it - u.sorted_y.begin())];
    const Eigen::Vector2d c = u.right_u[static_cast<size_t>(j)] - a;
    if (std::abs(c.dot(normal)) > options.epipolar_band) continue;
    const double along = c.dot(dir);
    if (along < -options.epipolar_band || along > len + options.epipolar_band) continue;
    any = true;
    const float d = DescriptorDistance(dl, right.descriptors.ptr<float>(j));
    if (d < bi.d1) {
      bi.d2 = bi.d1;
      bi.d1 = d;
      bi.index = j;
    } else if (d < bi.d2) {
      bi.d2 = d;
    }
    if (d < right_best.distance[static_cast<size_t>(j)]) {
      right_best.distance[static_cast<size_t>(j)] = d;
      right_best.left[static_cast<size_t>(j)] = static_cast<int>(i);
    }
  }
  return any;
}

/// The search along every left point's epipolar segment, in two halves of the left points on two
/// threads; each half keeps its own best left point per right point (for the mutual check), and
/// the halves are merged so that the result is the sequential one (ties go to the lower index).
RightBest SearchAll(const FeatureSet& left, const FeatureSet& right, const StereoGeometry& g, const Undistorted& u,
                    const StereoMatchOptions& options, std::vector<Best>& best, int* with_candidates) {
  constexpr int kParts = 2;
  std::array<RightBest, kParts> parts;
  std::array<int, kParts> part_with_candidates{};
  const size_t n_left = left.keypoints.size();
  cv::parallel_for_(cv::Range(0, kParts), [&](const cv::Range& r) {
    for (int part = r.start; part < r.end; ++part) {
      RightBest& rb = parts[static_cast<size_t>(part)];
      rb.distance.assign(right.keypoints.size(), std::numeric_limits<float>::max());
      rb.left.assign(right.keypoints.size(), -1);
      for (size_t i = n_left * static_cast<size_t>(part) / kParts; i < n_left * static_cast<size_t>(part + 1) / kParts;
           ++i)
        part_with_candidates[static_cast<size_t>(part)] += SearchSegment(i, left, right, g, u, options, best[i], rb);
    }
  });
  RightBest merged = std::move(parts[0]);
  for (int part = 1; part < kParts; ++part) {
    const RightBest& p = parts[static_cast<size_t>(part)];
    for (size_t j = 0; j < merged.distance.size(); ++j) {
      if (p.distance[j] < merged.distance[j]) {  // strictly: a lower part wins ties
        merged.distance[j] = p.distance[j];
        merged.left[j] = p.left[j];
      }
    }
  }
  for (int c : part_with_candidates) *with_candidates += c;
  return merged;
}

/// ZNCC along the epipolar direction at half-pixel steps, then a parabola through the peak (with
/// `subpixel`); false when a patch cannot be sampled or the correlation is too low.
bool CorrelateAlongLine(const FeatureSet& left, const FeatureSet& right, const Best& bi,
                        const StereoMatchOptions& options, StereoMatch& m) {
  const int h = options.zncc_half_window;
  const int n = (2 * h + 1) * (2 * h + 1);
  thread_local std::vector<float> lp, rp;
  lp.resize(static_cast<size_t>(n));
  rp.resize(static_cast<size_t>(n));
  if (!SamplePatch(left.gray, m.left_px, h, lp.data())) return false;
  const CorrelationPatch patch(lp.data(), n);
  const cv::Point2f step(static_cast<float>(bi.direction.x() * 0.5), static_cast<float>(bi.direction.y() * 0.5));
  constexpr int kSteps = 4;
  std::array<double, 2 * kSteps + 1> score{};
  int peak = kSteps;
  for (int s = -kSteps; s <= kSteps; ++s) {
    const int k = s + kSteps;
    score[static_cast<size_t>(k)] =
        (options.subpixel || s == 0) && SamplePatch(right.gray, m.right_px + s * step, h, rp.data())
            ? patch.With(rp.data())
            : -1;
    if (score[static_cast<size_t>(k)] > score[static_cast<size_t>(peak)]) peak = k;
  }
  if (!options.subpixel) peak = kSteps;
  double offset = peak - kSteps;
  if (options.subpixel && peak > 0 && peak < 2 * kSteps) {
    const double l = score[static_cast<size_t>(peak - 1)], c = score[static_cast<size_t>(peak)],
                 r = score[static_cast<size_t>(peak + 1)];
    const double denom = l - 2 * c + r;
    if (denom < 0) offset += std::clamp(0.5 * (l - r) / denom, -0.5, 0.5);
  }
  m.zncc = static_cast<float>(score[static_cast<size_t>(peak)]);
  if (options.zncc_check && m.zncc < options.min_zncc) return false;
  if (options.subpixel) m.right_px += static_cast<float>(offset) * step;
  return true;
}

/// Halves on either side of a depth edge follow different surfaces: the patch split both along
/// the epipolar line (for an edge across it, like an object's side) and across it must agree.
bool AgreesAcrossDepthEdges(const FeatureSet& left, const FeatureSet& right, const Best& bi,
                            const StereoMatchOptions& options, const StereoMatch& m) {
  const cv::Point2f dir(static_cast<float>(bi.direction.x()), static_cast<float>(bi.direction.y()));
  const EdgeWindow window(left.gray, m.left_px, right.gray, m.right_px, dir, options.edge_half_window, 3.0);
  for (bool split_across : {false, true}) {
    const auto halves = window.Offsets(split_across, options.half_peak_distance);
    const HalfPatch &a = halves[0], &b = halves[1];
    // A half whose correlation has no distinct peak along the line (an edge parallel to it, or
    // no texture: the aperture problem) cannot vouch for the disparity; at a T-junction of an
    // object's outline with a background edge it is the background half.
    // At a silhouette the background half finds its match far away (or nowhere): it neither
    // agrees on the offset nor correlates well nearby.
    if (std::min(a.margin, b.margin) < options.min_half_peak_margin ||
        std::abs(a.offset - b.offset) > options.max_half_disagreement ||
        std::min(a.zncc, b.zncc) < options.min_half_zncc)
      return false;
  }
  return true;
}

/// Triangulates `m` and checks its depth and reprojection; false when it fails.
bool Triangulate(const FeatureSet& left, const StereoGeometry& g, const Eigen::Vector2d& left_n,
                 const StereoMatchOptions& options, StereoMatch& m) {
  const Eigen::Vector2d rn = g.right.PixelToNormalized({m.right_px.x, m.right_px.y});
  const auto p = TriangulateMidpoint(left_n, rn, g.right_from_left);
  if (!p || p->z() < options.min_depth || p->z() > options.max_depth) return false;
  const auto pl = g.left.Project(*p);
  const auto pr = g.right.Project(g.right_from_left * *p);
  if (!pl || !pr) return false;
  if ((*pl - Eigen::Vector2d(m.left_px.x, m.left_px.y)).norm() > options.max_reprojection_error ||
      (*pr - Eigen::Vector2d(m.right_px.x, m.right_px.y)).norm() > options.max_reprojection_error)
    return false;
  m.point_in_left = *p;
  m.point_in_world = g.world_from_left * *p;
  if (!left.color.empty()) {
    m.color = left.color.at<cv::Vec3b>(static_cast<int>(std::lround(m.left_px.y)),
                                       static_cast<int>(std::lround(m.left_px.x)));
  }
  return true;
}

/// The stage a left point reached: 0 none, 1 ratio, 2 mutual, 3 ZNCC and half-patch checks,
/// 4 triangulated (then `m` is its match).
uint8_t Refine(size_t i, const FeatureSet& left, const FeatureSet& right, const StereoGeometry& g, const Undistorted& u,
               const Best& bi, const RightBest& right_best, const StereoMatchOptions& options, StereoMatch& m) {
  if (bi.index < 0 || bi.d1 > options.max_descriptor_distance) return 0;
  if (bi.d2 < std::numeric_limits<float>::max() && bi.d1 >= options.ratio * bi.d2) return 0;
  if (options.mutual && right_best.left[static_cast<size_t>(bi.index)] != static_cast<int>(i)) return 1;
  m.left = static_cast<int>(i);
  m.right = bi.index;
  m.left_px = left.keypoints[i].pt;
  m.right_px = right.keypoints[static_cast<size_t>(bi.index)].pt;
  if (options.snap_to_epipolar) {
    // The right point as detected lies up to epipolar_band off the line; only points on the line
    // are images of the left point's ray, so the refinement starts from the foot of the perpendicular.
    const CameraIntrinsics& kr = g.right.intrinsics();
    const Eigen::Vector2d& ru = u.right_u[static_cast<size_t>(bi.index)];
    const Eigen::Vector2d foot = bi.origin + bi.direction * (ru - bi.origin).dot(bi.direction);
    const auto px = g.right.Project({(foot.x() - kr.cx) / kr.fx, (foot.y() - kr.cy) / kr.fy, 1.0});
    if (px) m.right_px = cv::Point2f(static_cast<float>(px->x()), static_cast<float>(px->y()));
  }
  m.descriptor_distance = bi.d1;
  if ((options.zncc_check || options.subpixel) && !CorrelateAlongLine(left, right, bi, options, m)) return 2;
  if (options.max_half_disagreement > 0 && options.edge_half_window > 0 &&
      !AgreesAcrossDepthEdges(left, right, bi, options, m))
    return 2;
  return Triangulate(left, g, u.left_n[i], options, m) ? 4 : 3;
}

/// Points of an image in square cells of `cell` pixels, to visit those within a radius of a
/// position (a radius up to the cell size: the position's cell and its eight neighbours).
class PixelGrid {
 public:
  PixelGrid(const std::vector<cv::Point2f>& points, double cell) : points_(points), cell_(cell) {
    for (size_t k = 0; k < points.size(); ++k) cells_[Key(Cell(points[k].x), Cell(points[k].y))].push_back(k);
  }
  /// Calls visit(k) for each point k within `radius` of `p`, until it returns false.
  template <class Visit>
  void Within(cv::Point2f p, double radius, Visit visit) const {
    const int cx = Cell(p.x), cy = Cell(p.y);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (size_t k : it->second) {
          const cv::Point2f d = points_[k] - p;
          if (d.dot(d) <= radius * radius && !visit(k)) return;
        }
      }
    }
  }

 private:
  int Cell(float v) const { return static_cast<int>(std::floor(v / cell_)); }
  static int64_t Key(int cx, int cy) { return (static_cast<int64_t>(cx) << 32) ^ static_cast<uint32_t>(cy); }
  const std::vector<cv::Point2f>& points_;
  double cell_;
  std::unordered_map<int64_t, std::vector<size_t>> cells_;
};

/// The matches with at least `min_support` neighbours (by cyclopean position, within
/// `support_radius`) whose disparity gradient to them is within the limit.
std::vector<StereoMatch> Supported(const std::vector<StereoMatch>& matches, const StereoMatchOptions& options) {
  const size_t n = matches.size();
  std::vector<cv::Point2f> centre(n), disparity(n);
  for (size_t k = 0; k < n; ++k) {
    centre[k] = 0.5f * (matches[k].left_px + matches[k].right_px);
    disparity[k] = matches[k].right_px - matches[k].left_px;
  }
  const PixelGrid grid(centre, options.support_radius);
  const double limit2 = options.disparity_gradient_limit * options.disparity_gradient_limit;
  std::vector<StereoMatch> kept;
  for (size_t k = 0; k < n; ++k) {
    int support = 0;
    grid.Within(centre[k], options.support_radius, [&](size_t j) {
      const cv::Point2f dc = centre[j] - centre[k];
      const double dist2 = dc.dot(dc);
      if (j == k || dist2 < 1e-6) return true;
      const cv::Point2f dd = disparity[j] - disparity[k];
      if (dd.dot(dd) <= limit2 * dist2) ++support;
      return support < options.min_support;
    });
    if (support >= options.min_support) kept.push_back(matches[k]);
  }
  return kept;
}

/// The smallest and largest depth (left camera) of the matches within `radius` pixels of `p` in
/// the left image, and how many they are.
struct DepthRange {
  double near = std::numeric_limits<double>::max(), far = 0;
  int count = 0;
};
DepthRange DepthsNear(const std::vector<StereoMatch>& matches, const PixelGrid& left_grid, cv::Point2f p,
                      double radius) {
  DepthRange range;
  left_grid.Within(p, radius, [&](size_t k) {
    range.near = std::min(range.near, matches[k].point_in_left.z());
    range.far = std::max(range.far, matches[k].point_in_left.z());
    ++range.count;
    return true;
  });
  return range;
}

/// The line search of left point `i` (StereoMatchOptions::line_search) between depths `near` and
/// `far`: ZNCC of its patch at half-pixel steps along the right image's epipolar segment, widened
/// by `line_search_margin` pixels either way. Fills the line of `bi` and the match's right
/// position at the peak; false when the peak is too low or not distinct.
bool SearchAlongLine(cv::Point2f left_px, const Eigen::Vector2d& left_n, const FeatureSet& left,
                     const FeatureSet& right, const StereoGeometry& g, double near, double far,
                     const StereoMatchOptions& options, Best& bi, StereoMatch& m) {
  const CameraIntrinsics& kr = g.right.intrinsics();
  const Eigen::Vector3d ray(left_n.x(), left_n.y(), 1.0);
  if ((g.right_from_left * (ray * near)).z() <= 1e-6 || (g.right_from_left * (ray * far)).z() <= 1e-6) return false;
  const Eigen::Vector2d a = UndistortedRight(g, ray * near), b = UndistortedRight(g, ray * far);
  const double len = (b - a).norm();
  const Eigen::Vector2d dir = len > 1e-9 ? Eigen::Vector2d((b - a) / len) : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d start = a - options.line_search_margin * dir;
  const int steps = static_cast<int>(std::ceil((len + 2 * options.line_search_margin) / 0.5));
  const int h = options.zncc_half_window;
  const int n = (2 * h + 1) * (2 * h + 1);
  thread_local std::vector<float> lp, rp;
  thread_local std::vector<std::pair<double, double>> profile;  // (position along the line, ZNCC)
  lp.resize(static_cast<size_t>(n));
  rp.resize(static_cast<size_t>(n));
  profile.clear();
  m.left_px = left_px;
  if (!SamplePatch(left.gray, m.left_px, h, lp.data())) return false;
  const CorrelationPatch patch(lp.data(), n);
  double best = -2, best_t = 0;
  cv::Point2f best_px;
  for (int k = 0; k <= steps; ++k) {
    const double t = 0.5 * k;
    const Eigen::Vector2d q = start + t * dir;
    const auto px = g.right.Project({(q.x() - kr.cx) / kr.fx, (q.y() - kr.cy) / kr.fy, 1.0});
    if (!px) continue;
    const cv::Point2f p(static_cast<float>(px->x()), static_cast<float>(px->y()));
    if (!SamplePatch(right.gray, p, h, rp.data())) continue;
    const double z = patch.With(rp.data());
    profile.emplace_back(t, z);
    if (z > best) {
      best = z;
      best_t = t;
      best_px = p;
    }
  }
  if (best < options.line_search_min_zncc) return false;
  double second = -2;
  for (auto [t, z] : profile)
    if (std::abs(t - best_t) >= options.half_peak_distance) second = std::max(second, z);
  if (best - second < options.line_search_peak_margin) return false;
  bi.direction = dir;
  bi.origin = a;
  m.right = -1;
  m.right_px = best_px;
  m.descriptor_distance = 0;
  return true;
}

/// The line search of one left position and the checks of every match after it: sub-pixel
/// refinement, depth edges, triangulation.
bool CheckedAlongLine(cv::Point2f left_px, const Eigen::Vector2d& left_n, const FeatureSet& left,
                      const FeatureSet& right, const StereoGeometry& g, double near, double far,
                      const StereoMatchOptions& options, StereoMatch& m) {
  Best bi;
  return SearchAlongLine(left_px, left_n, left, right, g, near, far, options, bi, m) &&
         CorrelateAlongLine(left, right, bi, options, m) &&
         (options.max_half_disagreement <= 0 || options.edge_half_window <= 0 ||
          AgreesAcrossDepthEdges(left, right, bi, options, m)) &&
         Triangulate(left, g, left_n, options, m);
}

/// The matches the line search adds for the left points that `stage` says did not triangulate
/// with a right interest point, each checked as the others (in parallel, collected in order);
/// `sound` bound the depths searched, and none is added near one of `matched`.
std::vector<StereoMatch> LineSearch(const FeatureSet& left, const FeatureSet& right, const StereoGeometry& g,
                                    const Undistorted& u, const std::vector<uint8_t>& stage,
                                    const std::vector<StereoMatch>& sound, const std::vector<StereoMatch>& matched,
                                    const StereoMatchOptions& options) {
  std::vector<cv::Point2f> left_px(sound.size());
  for (size_t k = 0; k < sound.size(); ++k) left_px[k] = sound[k].left_px;
  const PixelGrid grid(left_px, options.support_radius);
  std::vector<StereoMatch> found(left.keypoints.size());
  std::vector<uint8_t> ok(left.keypoints.size(), 0);
  cv::parallel_for_(cv::Range(0, static_cast<int>(left.keypoints.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const auto k = static_cast<size_t>(i);
      if (stage[k] >= 4) continue;
      const DepthRange range = DepthsNear(sound, grid, left.keypoints[k].pt, options.support_radius);
      if (range.count < options.line_search_min_neighbours) continue;
      StereoMatch& m = found[k];
      m.left = i;
      ok[k] = CheckedAlongLine(left.keypoints[k].pt, u.left_n[k], left, right, g, range.near, range.far, options, m);
    }
  });
  // One image point is one match: a left point within `line_search_min_separation` pixels of a
  // matched one (or of one found before it) is the same point found by the other detector (a
  // Harris corner at an MSER centre), which the mutual check had left unmatched. The matched ones
  // the support check would drop count too: the twin's support could keep them.
  std::vector<cv::Point2f> matched_px(matched.size());
  for (size_t k = 0; k < matched.size(); ++k) matched_px[k] = matched[k].left_px;
  const PixelGrid matched_grid(matched_px, std::max(1.0, options.line_search_min_separation));
  const double separation2 = options.line_search_min_separation * options.line_search_min_separation;
  auto near_one = [&](cv::Point2f p, const std::vector<StereoMatch>& others) {
    return std::any_of(others.begin(), others.end(), [&](const StereoMatch& o) {
      const cv::Point2f d = o.left_px - p;
      return d.dot(d) < separation2;
    });
  };
  std::vector<StereoMatch> added;
  for (size_t k = 0; k < ok.size(); ++k) {
    if (!ok[k]) continue;
    bool taken = false;
    matched_grid.Within(found[k].left_px, options.line_search_min_separation, [&](size_t) {
      taken = true;
      return false;
    });
    if (!taken && !near_one(found[k].left_px, added)) added.push_back(found[k]);
  }
  return added;
}

}  // namespace

StereoMatchReport MatchStereo(const FeatureSet& left, const FeatureSet& right, const StereoGeometry& g,
                              const StereoMatchOptions& options) {
  options.Check();
  const auto t0 = SteadyClock::now();
  StereoMatchReport report;
  report.left_points = static_cast<int>(left.keypoints.size());
  report.right_points = static_cast<int>(right.keypoints.size());
  if (left.keypoints.empty() || right.keypoints.empty()) return report;
  CheckImageSizes(left, right, g);
  const Undistorted u = Undistort(left, right, g);
  std::vector<Best> best(left.keypoints.size());
  const RightBest right_best = SearchAll(left, right, g, u, options, best, &report.with_candidates);
  // Each left point is refined on its own (in parallel; collected in order, so the result does not
  // depend on the threads).
  std::vector<StereoMatch> refined(left.keypoints.size());
  std::vector<uint8_t> stage(left.keypoints.size(), 0);
  cv::parallel_for_(cv::Range(0, static_cast<int>(left.keypoints.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) {
      const auto k = static_cast<size_t>(i);
      stage[k] = Refine(k, left, right, g, u, best[k], right_best, options, refined[k]);
    }
  });
  for (size_t i = 0; i < stage.size(); ++i) {
    report.after_ratio += stage[i] >= 1;
    report.after_mutual += stage[i] >= 2;
    report.after_zncc += stage[i] >= 3;
    if (stage[i] == 4) report.matches.push_back(refined[i]);
  }
  report.triangulated = static_cast<int>(report.matches.size());
  if (options.line_search) {
    // Against the supported keypoint matches: a neighbour's depth bounds the search only when
    // it is itself a sound match. Adding matches only adds support to the others.
    const std::vector<StereoMatch> sound =
        options.min_support > 0 ? Supported(report.matches, options) : report.matches;
    const std::vector<StereoMatch> added = LineSearch(left, right, g, u, stage, sound, report.matches, options);
    report.matches.insert(report.matches.end(), added.begin(), added.end());
  }
  if (options.min_support > 0) report.matches = Supported(report.matches, options);
  report.supported = static_cast<int>(report.matches.size());
  for (const StereoMatch& m : report.matches) report.along_line += m.right < 0;
  report.ms = MsSince(t0);
  return report;
}

std::optional<StereoMatch> MatchAlongLine(const FeatureSet& left, const FeatureSet& right, cv::Point2f left_px,
                                          const StereoGeometry& g, double near, double far,
                                          const StereoMatchOptions& options) {
  options.Check();
  CheckImageSizes(left, right, g);
  if (!(near > 0 && far > near)) throw std::invalid_argument("stereo matching: need 0 < near < far along the line");
  StereoMatch m;
  const Eigen::Vector2d left_n = g.left.PixelToNormalized({left_px.x, left_px.y});
  if (!CheckedAlongLine(left_px, left_n, left, right, g, near, far, options, m)) return std::nullopt;
  return m;
}

}  // namespace saccade
