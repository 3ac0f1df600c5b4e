#include "engine/features/stereo_matcher.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <unordered_map>

namespace saccade {
namespace {

using Clock = std::chrono::steady_clock;

float DescriptorDistance(const float* a, const float* b) {
  float sum = 0;
  for (int k = 0; k < 128; ++k) {
    const float d = a[k] - b[k];
    sum += d * d;
  }
  return std::sqrt(sum);
}

cv::Mat Patch(const cv::Mat& gray, cv::Point2f centre, int h) {
  const float margin = static_cast<float>(h + 2);
  if (centre.x < margin || centre.y < margin || centre.x > gray.cols - 1 - margin ||
      centre.y > gray.rows - 1 - margin) {
    return {};
  }
  cv::Mat patch;
  cv::getRectSubPix(gray, cv::Size(2 * h + 1, 2 * h + 1), centre, patch, CV_32F);
  return patch;
}

double Zncc(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return -1.0;
  cv::Scalar ma, sa, mb, sb;
  cv::meanStdDev(a, ma, sa);
  cv::meanStdDev(b, mb, sb);
  if (sa[0] < 1e-3 || sb[0] < 1e-3) return -1.0;
  const double n = static_cast<double>(a.total());
  return ((a - ma[0]).dot(b - mb[0])) / (n * sa[0] * sb[0]);
}

/// Offset (pixels, along `dir`) in [-range, range] at which a half patch of the left image best
/// matches the right image, by ZNCC at half-pixel steps; `peak_margin` is how much that best
/// correlation exceeds the best one at least `peak_distance` pixels away from it. The half patch is the set of window
/// pixels (u, v) (u along the epipolar direction, v across it) with side * v > 0 when
/// `split_across`, else side * u > 0.
double HalfPatchOffset(const cv::Mat& left, cv::Point2f pl, const cv::Mat& right, cv::Point2f pr, cv::Point2f dir,
                       int h, int side, bool split_across, double range, double peak_distance, double* best_zncc,
                       double* peak_margin) {
  const cv::Point2f across(-dir.y, dir.x);
  std::vector<cv::Point2f> offsets;
  for (int v = -h; v <= h; ++v) {
    for (int u = -h; u <= h; ++u) {
      if ((split_across ? side * v : side * u) > 0) {
        offsets.push_back(static_cast<float>(u) * dir + static_cast<float>(v) * across);
      }
    }
  }
  auto sample = [](const cv::Mat& img, cv::Point2f p) {
    const int x = static_cast<int>(std::floor(p.x)), y = static_cast<int>(std::floor(p.y));
    if (x < 0 || y < 0 || x + 1 >= img.cols || y + 1 >= img.rows) return -1.0f;
    const float fx = p.x - static_cast<float>(x), fy = p.y - static_cast<float>(y);
    const uchar* r0 = img.ptr<uchar>(y);
    const uchar* r1 = img.ptr<uchar>(y + 1);
    return (1 - fy) * ((1 - fx) * r0[x] + fx * r0[x + 1]) + fy * ((1 - fx) * r1[x] + fx * r1[x + 1]);
  };
  std::vector<float> a(offsets.size()), b(offsets.size());
  for (size_t k = 0; k < offsets.size(); ++k) a[k] = sample(left, pl + offsets[k]);
  double ma = 0;
  for (float v : a) ma += v;
  ma /= static_cast<double>(a.size());
  double va = 0;
  for (float v : a) va += (v - ma) * (v - ma);
  double best = -2, best_offset = 0;
  std::vector<std::pair<double, double>> profile;
  for (double s = -range; s <= range + 1e-9; s += 0.5) {
    const cv::Point2f c = pr + static_cast<float>(s) * dir;
    double mb = 0;
    bool inside = true;
    for (size_t k = 0; k < offsets.size(); ++k) {
      b[k] = sample(right, c + offsets[k]);
      inside = inside && b[k] >= 0;
      mb += b[k];
    }
    if (!inside) continue;
    mb /= static_cast<double>(b.size());
    double vb = 0, cov = 0;
    for (size_t k = 0; k < b.size(); ++k) {
      vb += (b[k] - mb) * (b[k] - mb);
      cov += (a[k] - ma) * (b[k] - mb);
    }
    const double z = va > 1e-6 && vb > 1e-6 ? cov / std::sqrt(va * vb) : -1;
    profile.emplace_back(s, z);
    if (z > best) {
      best = z;
      best_offset = s;
    }
  }
  *best_zncc = best;
  double second = -2;
  for (auto [s, z] : profile)
    if (std::abs(s - best_offset) >= peak_distance) second = std::max(second, z);
  *peak_margin = best - second;
  return best_offset;
}

}  // namespace

void StereoMatchOptions::Check() const {
  if (!(epipolar_band > 0)) throw std::invalid_argument("stereo matching: epipolar_band must be > 0");
  if (!(min_depth > 0 && max_depth > min_depth))
    throw std::invalid_argument("stereo matching: need 0 < min_depth < max_depth");
  if (!(ratio > 0 && ratio <= 1)) throw std::invalid_argument("stereo matching: ratio must be in (0, 1]");
  if (zncc_half_window < 1 || zncc_half_window > 15)
    throw std::invalid_argument("stereo matching: zncc_half_window in [1, 15]");
  if (!(min_zncc >= -1 && min_zncc <= 1)) throw std::invalid_argument("stereo matching: min_zncc in [-1, 1]");
  if (!(min_half_peak_margin >= 0 && min_half_peak_margin < 2))
    throw std::invalid_argument("stereo matching: min_half_peak_margin in [0, 2)");
  if (!(half_peak_distance > 0 && half_peak_distance <= 3))
    throw std::invalid_argument("stereo matching: half_peak_distance in (0, 3]");
  if (!(max_reprojection_error > 0)) throw std::invalid_argument("stereo matching: max_reprojection_error must be > 0");
  if (min_support < 0) throw std::invalid_argument("stereo matching: min_support must be >= 0");
  if (!(support_radius > 0)) throw std::invalid_argument("stereo matching: support_radius must be > 0");
  if (!(disparity_gradient_limit > 0))
    throw std::invalid_argument("stereo matching: disparity_gradient_limit must be > 0");
}

StereoMatchReport MatchStereo(const FeatureSet& left, const FeatureSet& right, const StereoGeometry& g,
                              const StereoMatchOptions& options) {
  options.Check();
  const auto t0 = Clock::now();
  StereoMatchReport report;
  report.left_points = static_cast<int>(left.keypoints.size());
  report.right_points = static_cast<int>(right.keypoints.size());
  if (left.keypoints.empty() || right.keypoints.empty()) return report;
  const CameraIntrinsics& kr = g.right.intrinsics();
  const CameraIntrinsics& kl = g.left.intrinsics();
  if (left.gray.cols != kl.width || left.gray.rows != kl.height || right.gray.cols != kr.width ||
      right.gray.rows != kr.height) {
    throw std::invalid_argument("stereo matching: image size " + std::to_string(left.gray.cols) + "x" +
                                std::to_string(left.gray.rows) + " / " + std::to_string(right.gray.cols) + "x" +
                                std::to_string(right.gray.rows) + " does not fit the calibration (" +
                                std::to_string(kl.width) + "x" + std::to_string(kl.height) + ")");
  }

  // Undistorted positions: normalised in the left image, undistorted pixels in the right one.
  std::vector<Eigen::Vector2d> left_n(left.keypoints.size());
  for (size_t i = 0; i < left.keypoints.size(); ++i) {
    left_n[i] = g.left.PixelToNormalized({left.keypoints[i].pt.x, left.keypoints[i].pt.y});
  }
  std::vector<Eigen::Vector2d> right_u(right.keypoints.size());
  for (size_t j = 0; j < right.keypoints.size(); ++j) {
    const Eigen::Vector2d n = g.right.PixelToNormalized({right.keypoints[j].pt.x, right.keypoints[j].pt.y});
    right_u[j] = {kr.fx * n.x() + kr.cx, kr.fy * n.y() + kr.cy};
  }
  std::vector<int> by_y(right.keypoints.size());
  std::iota(by_y.begin(), by_y.end(), 0);
  std::sort(by_y.begin(), by_y.end(), [&](int a, int b) { return right_u[a].y() < right_u[b].y(); });
  std::vector<double> sorted_y(by_y.size());
  for (size_t k = 0; k < by_y.size(); ++k) sorted_y[k] = right_u[static_cast<size_t>(by_y[k])].y();

  auto project_right = [&](const Eigen::Vector3d& p_left) -> Eigen::Vector2d {
    const Eigen::Vector3d p = g.right_from_left * p_left;
    return {kr.fx * p.x() / p.z() + kr.cx, kr.fy * p.y() / p.z() + kr.cy};
  };

  struct Best {
    int index = -1;
    float d1 = std::numeric_limits<float>::max(), d2 = std::numeric_limits<float>::max();
    Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  // epipolar direction in the right image
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();      // a point of the epipolar line (undistorted)
  };
  std::vector<Best> best(left.keypoints.size());
  std::vector<float> right_best(right.keypoints.size(), std::numeric_limits<float>::max());
  std::vector<int> right_best_left(right.keypoints.size(), -1);

  for (size_t i = 0; i < left.keypoints.size(); ++i) {
    const Eigen::Vector3d ray(left_n[i].x(), left_n[i].y(), 1.0);
    // The segment of depths [min, max] seen from the right camera (clipped in front of it).
    double near_d = options.min_depth, far_d = options.max_depth;
    if ((g.right_from_left * (ray * near_d)).z() <= 1e-6) continue;
    while ((g.right_from_left * (ray * far_d)).z() <= 1e-6 && far_d > near_d) far_d *= 0.5;
    const Eigen::Vector2d a = project_right(ray * near_d), b = project_right(ray * far_d);
    const Eigen::Vector2d ab = b - a;
    const double len = ab.norm();
    const Eigen::Vector2d dir = len > 1e-9 ? Eigen::Vector2d(ab / len) : Eigen::Vector2d::UnitX();
    const Eigen::Vector2d normal(-dir.y(), dir.x());
    const double ylo = std::min(a.y(), b.y()) - options.epipolar_band,
                 yhi = std::max(a.y(), b.y()) + options.epipolar_band;
    const auto lo = std::lower_bound(sorted_y.begin(), sorted_y.end(), ylo);
    const auto hi = std::upper_bound(sorted_y.begin(), sorted_y.end(), yhi);
    Best& bi = best[i];
    bi.direction = dir;
    bi.origin = a;
    bool any = false;
    const float* dl = left.descriptors.ptr<float>(static_cast<int>(i));
    for (auto it = lo; it != hi; ++it) {
      const int j = by_y[static_cast<size_t>(it - sorted_y.begin())];
      const Eigen::Vector2d c = right_u[static_cast<size_t>(j)] - a;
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
      if (d < right_best[static_cast<size_t>(j)]) {
        right_best[static_cast<size_t>(j)] = d;
        right_best_left[static_cast<size_t>(j)] = static_cast<int>(i);
      }
    }
    report.with_candidates += any;
  }

  const int h = options.zncc_half_window;
  // Each left point is refined on its own (in parallel; collected in order, so the result does not
  // depend on the threads). The stage a point reached: 0 none, 1 ratio, 2 mutual, 3 ZNCC and
  // half-patch checks, 4 triangulated.
  std::vector<StereoMatch> refined(left.keypoints.size());
  std::vector<uint8_t> stage(left.keypoints.size(), 0);
  auto refine = [&](size_t i) -> uint8_t {
    const Best& bi = best[i];
    if (bi.index < 0 || bi.d1 > options.max_descriptor_distance) return 0;
    if (bi.d2 < std::numeric_limits<float>::max() && bi.d1 >= options.ratio * bi.d2) return 0;
    if (options.mutual && right_best_left[static_cast<size_t>(bi.index)] != static_cast<int>(i)) return 1;
    StereoMatch& m = refined[i];
    m.left = static_cast<int>(i);
    m.right = bi.index;
    m.left_px = left.keypoints[i].pt;
    m.right_px = right.keypoints[static_cast<size_t>(bi.index)].pt;
    if (options.snap_to_epipolar) {
      // The right point as detected lies up to epipolar_band off the line; only points on the line
      // are images of the left point's ray, so the refinement starts from the foot of the perpendicular.
      const Eigen::Vector2d& ru = right_u[static_cast<size_t>(bi.index)];
      const Eigen::Vector2d foot = bi.origin + bi.direction * (ru - bi.origin).dot(bi.direction);
      const auto px = g.right.Project({(foot.x() - kr.cx) / kr.fx, (foot.y() - kr.cy) / kr.fy, 1.0});
      if (px) m.right_px = cv::Point2f(static_cast<float>(px->x()), static_cast<float>(px->y()));
    }
    m.descriptor_distance = bi.d1;
    if (options.zncc_check || options.subpixel) {
      const cv::Mat lp = Patch(left.gray, m.left_px, h);
      if (lp.empty()) return 2;
      // ZNCC along the epipolar direction, at half-pixel steps, then a parabola through the peak.
      const cv::Point2f step(static_cast<float>(bi.direction.x() * 0.5), static_cast<float>(bi.direction.y() * 0.5));
      constexpr int kSteps = 4;
      std::array<double, 2 * kSteps + 1> score{};
      int peak = kSteps;
      for (int s = -kSteps; s <= kSteps; ++s) {
        const int k = s + kSteps;
        score[static_cast<size_t>(k)] =
            options.subpixel || s == 0 ? Zncc(lp, Patch(right.gray, m.right_px + s * step, h)) : -1;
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
      if (options.zncc_check && m.zncc < options.min_zncc) return 2;
      if (options.subpixel) m.right_px += static_cast<float>(offset) * step;
    }
    if (options.max_half_disagreement > 0 && options.edge_half_window > 0) {
      const cv::Point2f dir(static_cast<float>(bi.direction.x()), static_cast<float>(bi.direction.y()));
      // Halves on either side of a depth edge follow different surfaces: split the patch both
      // along the epipolar line (for an edge across it, like an object's side) and across it.
      const int hw = options.edge_half_window;
      bool edge = false;
      for (bool split_across : {false, true}) {
        double za = 0, zb = 0, da = 0, db = 0;
        const double a = HalfPatchOffset(left.gray, m.left_px, right.gray, m.right_px, dir, hw, 1, split_across, 3.0,
                                         options.half_peak_distance, &za, &da);
        const double b = HalfPatchOffset(left.gray, m.left_px, right.gray, m.right_px, dir, hw, -1, split_across, 3.0,
                                         options.half_peak_distance, &zb, &db);
        // A half whose correlation has no distinct peak along the line (an edge parallel to it, or
        // no texture: the aperture problem) cannot vouch for the disparity; at a T-junction of an
        // object's outline with a background edge it is the background half.
        edge = edge || std::min(da, db) < options.min_half_peak_margin;
        // At a silhouette the background half finds its match far away (or nowhere): it neither
        // agrees on the offset nor correlates well nearby.
        edge = edge || std::abs(a - b) > options.max_half_disagreement || std::min(za, zb) < options.min_half_zncc;
      }
      if (edge) return 2;
    }
    const Eigen::Vector2d rn = g.right.PixelToNormalized({m.right_px.x, m.right_px.y});
    const auto p = TriangulateMidpoint(left_n[i], rn, g.right_from_left);
    if (!p || p->z() < options.min_depth || p->z() > options.max_depth) return 3;
    const auto pl = g.left.Project(*p);
    const auto pr = g.right.Project(g.right_from_left * *p);
    if (!pl || !pr) return 3;
    if ((*pl - Eigen::Vector2d(m.left_px.x, m.left_px.y)).norm() > options.max_reprojection_error ||
        (*pr - Eigen::Vector2d(m.right_px.x, m.right_px.y)).norm() > options.max_reprojection_error) {
      return 3;
    }
    m.point_in_left = *p;
    m.point_in_world = g.world_from_left * *p;
    if (!left.color.empty()) {
      m.color = left.color.at<cv::Vec3b>(static_cast<int>(std::lround(m.left_px.y)),
                                         static_cast<int>(std::lround(m.left_px.x)));
    }
    return 4;
  };
  cv::parallel_for_(cv::Range(0, static_cast<int>(left.keypoints.size())), [&](const cv::Range& r) {
    for (int i = r.start; i < r.end; ++i) stage[static_cast<size_t>(i)] = refine(static_cast<size_t>(i));
  });
  for (size_t i = 0; i < stage.size(); ++i) {
    report.after_ratio += stage[i] >= 1;
    report.after_mutual += stage[i] >= 2;
    report.after_zncc += stage[i] >= 3;
    if (stage[i] == 4) report.matches.push_back(refined[i]);
  }
  report.triangulated = static_cast<int>(report.matches.size());
  if (options.min_support > 0) {
    // Neighbours by cyclopean position, through a grid of support_radius-sized cells.
    const size_t n = report.matches.size();
    std::vector<cv::Point2f> centre(n), disparity(n);
    for (size_t k = 0; k < n; ++k) {
      centre[k] = 0.5f * (report.matches[k].left_px + report.matches[k].right_px);
      disparity[k] = report.matches[k].right_px - report.matches[k].left_px;
    }
    const float cell = static_cast<float>(options.support_radius);
    std::unordered_map<int64_t, std::vector<int>> grid;
    auto key = [](int cx, int cy) { return (static_cast<int64_t>(cx) << 32) ^ static_cast<uint32_t>(cy); };
    for (size_t k = 0; k < n; ++k) {
      grid[key(static_cast<int>(std::floor(centre[k].x / cell)), static_cast<int>(std::floor(centre[k].y / cell)))]
          .push_back(static_cast<int>(k));
    }
    const double r2 = options.support_radius * options.support_radius;
    std::vector<StereoMatch> kept;
    for (size_t k = 0; k < n; ++k) {
      const int cx = static_cast<int>(std::floor(centre[k].x / cell)),
                cy = static_cast<int>(std::floor(centre[k].y / cell));
      int support = 0;
      for (int dy = -1; dy <= 1 && support < options.min_support; ++dy) {
        for (int dx = -1; dx <= 1 && support < options.min_support; ++dx) {
          auto it = grid.find(key(cx + dx, cy + dy));
          if (it == grid.end()) continue;
          for (int j : it->second) {
            if (static_cast<size_t>(j) == k) continue;
            const cv::Point2f dc = centre[static_cast<size_t>(j)] - centre[k];
            const double dist2 = dc.dot(dc);
            if (dist2 > r2 || dist2 < 1e-6) continue;
            const cv::Point2f dd = disparity[static_cast<size_t>(j)] - disparity[k];
            if (dd.dot(dd) <= options.disparity_gradient_limit * options.disparity_gradient_limit * dist2) ++support;
          }
        }
      }
      if (support >= options.min_support) kept.push_back(report.matches[k]);
    }
    report.matches = std::move(kept);
  }
  report.supported = static_cast<int>(report.matches.size());
  report.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return report;
}

}  // namespace saccade
