#pragma once
// Stereo correspondences between the interest points of a calibrated pair, constrained by the
// epipolar geometry (the paper's section III.A), and their triangulation to 3-D points.
//
// A left point's candidates are the right points near the segment of its epipolar line that
// corresponds to depths in [min_depth, max_depth] (the left ray between those depths projected
// into the right image, in undistorted coordinates): this uses the calibration directly and works
// for verging, unrectified pairs as well as rectified ones. Among the candidates, the SIFT
// descriptor distance decides, with Lowe's ratio test and a mutual (one-to-one) check. Each match
// is then moved onto the epipolar line (the detected right point lies up to the band off it),
// verified by the zero-mean normalised cross-correlation (ZNCC) of small patches, refined to
// sub-pixel precision along the line (parabola through the ZNCC peak), checked for a depth edge
// (the two halves of a patch must each pin the same disparity) and triangulated; a point whose
// reprojection error is too large is dropped.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "engine/features/features.h"
#include "engine/geometry/stereo.h"
#include "engine/util/option_fields.h"

namespace saccade {

struct StereoMatchOptions {
  double epipolar_band = 1.0;            ///< pixels: largest distance of a candidate to the epipolar line
  double min_depth = 0.2;                ///< metres along the left camera's axis
  double max_depth = 6.0;                ///< metres
  double ratio = 0.8;                    ///< Lowe's ratio: best distance < ratio * second best
  double max_descriptor_distance = 350;  ///< SIFT L2 distance above which nothing matches
  bool mutual = true;                    ///< keep a match only if each point is the other's best candidate
  bool zncc_check = true;                ///< verify matches by patch correlation
  int zncc_half_window = 3;              ///< patch of (2h+1)^2 pixels
  double min_zncc = 0.8;                 ///< smallest accepted correlation
  bool subpixel = true;                  ///< refine the right point along the epipolar line
  bool snap_to_epipolar = true;          ///< start that refinement on the line, not at the detected point
  /// Depth-edge check: the best offsets along the epipolar line of the two halves of a
  /// (2 * edge_half_window + 1)^2 patch, split across the line, must agree within
  /// `max_half_disagreement` pixels. At an occlusion contour each half follows its own surface and
  /// the "corner" seen there is no point of either; such matches are dropped. 0 disables it.
  int edge_half_window = 5;
  double max_half_disagreement = 1.0;
  double min_half_zncc = 0.6;  ///< and each half must correlate at least this well near the match
  /// and each half's correlation peak must stand `min_half_peak_margin` above its best correlation
  /// `half_peak_distance` or more pixels away along the line (the search spans +-3 pixels): a half
  /// whose correlation is flat along the line (an edge parallel to it, or no texture: the aperture
  /// problem) cannot pin the disparity and does not vouch for the match. At the T-junction of an
  /// object's outline with a background edge that runs along the line, it is the background half.
  double min_half_peak_margin = 0.05;
  double half_peak_distance = 2.5;      ///< pixels
  double max_reprojection_error = 1.0;  ///< pixels, in either image, after triangulation
  /// Disparity-gradient support (after Pollard, Mayhew & Frisby 1985): a match needs at least
  /// `min_support` other matches within `support_radius` pixels whose disparity gradient with it,
  /// |(r_i - l_i) - (r_j - l_j)| / |c_i - c_j| (c the cyclopean point between left and right),
  /// is at most `disparity_gradient_limit`. Isolated false matches fail; a true match at a depth
  /// edge keeps the support of its own surface. 0 disables the check.
  int min_support = 2;
  double support_radius = 40;  ///< pixels
  double disparity_gradient_limit = 0.2;
  /// Line search: the detectors find an object's point in one image of the pair but not in the
  /// other about half the time (measured against the simulator's ground truth, at a metre and in
  /// the fovea alike), and such a point has no right interest point to match. It is looked for
  /// along its epipolar line by patch correlation instead, between the depths of at least
  /// `line_search_min_neighbours` of its matched neighbours within `support_radius` pixels
  /// (widened by `line_search_margin` pixels either way): the best correlation there must reach
  /// `line_search_min_zncc` and stand `line_search_peak_margin` above every correlation
  /// `half_peak_distance` or more pixels from it, and the match then passes the sub-pixel,
  /// depth-edge, triangulation and support checks of the others. Its `right` index is -1.
  bool line_search = false;
  int line_search_min_neighbours = 2;
  double line_search_margin = 3;  ///< pixels
  double line_search_min_zncc = 0.9;
  double line_search_peak_margin = 0.1;
  double line_search_min_separation = 2;  ///< pixels from a matched left point (the same point twice)
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("epipolar_band", o.epipolar_band, Range::Above(0), "pixels from the epipolar line");
    v.Field("min_depth", o.min_depth, Range::Above(0), "metres along the left camera's axis");
    v.Field("max_depth", o.max_depth, "metres along the left camera's axis");
    v.Field("ratio", o.ratio, Range{0, 1, true, false}, "Lowe's ratio");
    v.Field("max_descriptor_distance", o.max_descriptor_distance, "SIFT L2 distance above which nothing matches");
    v.Field("mutual", o.mutual, "keep a match only if each point is the other's best candidate");
    v.Field("zncc_check", o.zncc_check, "verify matches by patch correlation");
    v.Field("zncc_half_window", o.zncc_half_window, Range{1, 15}, "patch of (2h+1)^2 pixels");
    v.Field("min_zncc", o.min_zncc, Range{-1, 1}, "smallest accepted correlation");
    v.Field("subpixel", o.subpixel, "refine the right point along the epipolar line");
    v.Field("snap_to_epipolar", o.snap_to_epipolar, "start that refinement on the line, not at the detected point");
    v.Field("edge_half_window", o.edge_half_window, "half window of the depth-edge check (pixels)");
    v.Field("max_half_disagreement", o.max_half_disagreement,
            "depth-edge check: largest disparity disagreement of the two half windows");
    v.Field("min_half_zncc", o.min_half_zncc, "and each half must correlate at least this well near the match");
    v.Field("min_half_peak_margin", o.min_half_peak_margin, Range{0, 2, false, true},
            "depth-edge check: margin of each half's correlation peak");
    v.Field("half_peak_distance", o.half_peak_distance, Range{0, 3, true, false},
            "depth-edge check: pixels from the peak of a rival peak");
    v.Field("max_reprojection_error", o.max_reprojection_error, Range::Above(0),
            "pixels, in either image, after triangulation");
    v.Field("min_support", o.min_support, Range::AtLeast(0),
            "disparity-gradient support a match needs (Pollard, Mayhew & Frisby)");
    v.Field("support_radius", o.support_radius, Range::Above(0), "disparity-gradient support: pixels");
    v.Field("disparity_gradient_limit", o.disparity_gradient_limit, Range::Above(0),
            "disparity-gradient support: largest gradient");
    v.Field("line_search", o.line_search,
            "look for a left point no right interest point matches along its epipolar line (patch correlation)");
    v.Field("line_search_min_neighbours", o.line_search_min_neighbours, Range::AtLeast(1),
            "line search: matched neighbours within support_radius whose depths bound the search");
    v.Field("line_search_margin", o.line_search_margin, Range::AtLeast(0),
            "line search: pixels beyond the neighbours' depths, either way");
    v.Field("line_search_min_zncc", o.line_search_min_zncc, Range{-1, 1}, "line search: smallest peak correlation");
    v.Field("line_search_peak_margin", o.line_search_peak_margin, Range{0, 2},
            "line search: margin of the peak over the correlations half_peak_distance or more away");
    v.Field("line_search_min_separation", o.line_search_min_separation, Range::AtLeast(0),
            "line search: pixels from a matched left point within which none is added");
  }
};

struct StereoMatch {
  int left = -1, right = -1;      ///< keypoint indices (right: -1 for a match of the line search)
  cv::Point2f left_px, right_px;  ///< image positions (right one refined)
  float descriptor_distance = 0;
  float zncc = 0;
  Eigen::Vector3d point_in_left = Eigen::Vector3d::Zero();   ///< triangulated, left camera frame
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();  ///< world frame
  cv::Vec3b color{0, 0, 0};                                  ///< BGR at the left point
};

struct StereoMatchReport {
  int left_points = 0, right_points = 0;
  int with_candidates = 0;  ///< left points with at least one epipolar candidate
  /// Left points that passed each stage of the match with a right interest point.
  int after_ratio = 0, after_mutual = 0, after_zncc = 0, triangulated = 0;
  int supported = 0;   ///< matches kept by the support check, the line search's among them
  int along_line = 0;  ///< of the supported matches, those the line search found
  double ms = 0;
  std::vector<StereoMatch> matches;
};

StereoMatchReport MatchStereo(const FeatureSet& left, const FeatureSet& right, const StereoGeometry& geometry,
                              const StereoMatchOptions& options);

/// The match of one left image position found by the line search alone (its grey images: `left`
/// and `right` need no keypoints), between depths `near` and `far` along its ray, and checked as
/// every match is; nothing when a check refuses it. Its `left` and `right` indices are -1.
std::optional<StereoMatch> MatchAlongLine(const FeatureSet& left, const FeatureSet& right, cv::Point2f left_px,
                                          const StereoGeometry& geometry, double near, double far,
                                          const StereoMatchOptions& options);

}  // namespace saccade
