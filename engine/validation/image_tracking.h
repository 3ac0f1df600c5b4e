#pragma once
// Features found again in the images where the object's motion puts them (tracking by search,
// after Lucas-Kanade and the "search by projection" of feature-based SLAM).
//
// A feature is confirmed by a move only when the interest point detector finds it again in the
// view after the move, and at a metre or in the fovea it finds the same point again about half
// the time: the other half are lost although they are in plain sight. Once the object's motion is
// known, each feature of the view before the move that nothing matched is projected into the view
// after it, and its image patch from before is looked for there: warped by the affine map that the
// motion induces around it (the patch taken as fronto-parallel to the camera before the move),
// correlated (ZNCC) at half-pixel steps within `search_radius` pixels of the prediction. Where it
// correlates well and distinctly, the position is matched along its epipolar line in the right
// image (the stereo matcher's line search, between depths that the prediction bounds) and
// triangulated; the feature is found again when that point lies within `radius` of where the
// motion puts it. It joins the cloud after the move with its descriptor from before; where the
// cloud has a point already that no match holds (the detector found the feature again and its
// descriptor was refused), the search shows whether it is the feature, and matches it. The same
// search runs backwards too, for the points near the object after the move that nothing matched:
// each is looked for in the images before the move under the inverse motion, and joins the cloud
// before it.

#include <vector>

#include "engine/features/stereo_matcher.h"
#include "engine/geometry/camera.h"
#include "engine/geometry/rigid.h"
#include "engine/util/option_fields.h"
#include "engine/validation/validation.h"

namespace saccade {

struct ImageTrackingOptions {
  bool enabled = true;
  int half_window = 4;         ///< the patch is (2h+1)^2 pixels
  double search_radius = 2.5;  ///< pixels around the predicted position, either way
  double min_zncc = 0.92;      ///< smallest correlation of the warped patch
  /// the best correlation must exceed every correlation at least 1.5 pixels from it by this much
  double min_peak_margin = 0.03;
  double radius = 0.004;         ///< metres: the triangulated point's largest distance to the prediction
  double min_free_pixels = 1.5;  ///< an existing point of the cloud closer than this: nothing is added
  /// Also the other way: the points of the view after the move near the object's confirmed ones
  /// (within `backward_radius`) that nothing confirmed are looked for in the images before it,
  /// under the inverse motion. The detector misses a point before the move as often as after it,
  /// and such a point, in view both times, is the object's as surely as one found forwards.
  bool backward = true;
  double backward_radius = 0.02;  ///< metres from the nearest confirmed point after the move
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("enabled", o.enabled, "look for the features no match found in the images, under the object's motion");
    v.Field("half_window", o.half_window, Range{2, 12}, "the patch is (2h+1)^2 pixels");
    v.Field("search_radius", o.search_radius, Range{0.5, 10}, "pixels around the predicted position");
    v.Field("min_zncc", o.min_zncc, Range{-1, 1}, "smallest correlation of the warped patch");
    v.Field("min_peak_margin", o.min_peak_margin, Range{0, 2}, "margin of the peak over correlations 1.5 px away");
    v.Field("radius", o.radius, Range::Above(0), "metres from the predicted position");
    v.Field("min_free_pixels", o.min_free_pixels, Range::AtLeast(0),
            "pixels to the nearest point of the cloud after the move");
    v.Field("backward", o.backward,
            "look for the unconfirmed points near the object after the move in the images before it");
    v.Field("backward_radius", o.backward_radius, Range::Above(0),
            "metres from the nearest confirmed point after the move, of the points looked for backwards");
  }
};

/// One side of a move for the search: the cloud with its grey images, and its stereo pair's
/// geometry (the left camera's pose in the world included).
struct TrackedView {
  const FeatureCloud* cloud = nullptr;
  StereoGeometry geometry;
};

struct ImageTrackingReport {
  int looked_for = 0;          ///< features projected into the view after the move
  int correlated = 0;          ///< of them, found by the patch search in the left image
  int found = 0;               ///< and matched in the right image where the motion puts them
  int at_existing_points = 0;  ///< of `matches`, to points the cloud after already had
  /// before index -> index of the point added to the cloud after, or of the unmatched point of it
  /// found there
  std::vector<FeatureMatch> matches;
  double ms = 0;
};

/// Looks for the features `which` of `before` (world frame) in the images of `after` under
/// `motion` (after = motion * before, world frame); appends each one found to `after_cloud` (the
/// cloud of `after`: its position, image position and the descriptor from before) and returns
/// the matches. `stereo` is the stereo matcher's options (line search and checks). Where the
/// cloud already has a point within `min_free_pixels` of the prediction nothing is added; when
/// `unmatched` (one flag per point of `after_cloud`) says that no match holds that point, the
/// feature is matched to it if the search finds the patch there, within `min_free_pixels` of it,
/// and the point lies within `radius` of the prediction (the detector found the feature again and
/// its descriptor was refused).
ImageTrackingReport FindAgainInImages(const TrackedView& before, const std::vector<int>& which,
                                      const StereoGeometry& after, FeatureCloud& after_cloud, const Isometry3d& motion,
                                      const StereoMatchOptions& stereo, const ImageTrackingOptions& options,
                                      const std::vector<bool>* unmatched = nullptr);

/// The features of `hypothesis` (indices of `before`) that a validated RBMF `report` neither
/// confirmed nor made candidates, looked for under its motion (FindAgainInImages): those found
/// join `after_cloud` and the report's confirmed features.
ImageTrackingReport ConfirmFoundAgain(const TrackedView& before, const std::vector<int>& hypothesis,
                                      const StereoGeometry& after, FeatureCloud& after_cloud,
                                      const StereoMatchOptions& stereo, const ImageTrackingOptions& options,
                                      ValidationReport& report);

/// The other direction (ImageTrackingOptions::backward): the points of `after` within
/// `backward_radius` of the features a validated RBMF `report` confirmed, that it neither confirmed
/// nor made candidates, looked for in the images of `before` under the inverse of its motion. Each
/// one found joins `before_cloud` (appended: its position there, with the descriptor after the
/// move) and the report's confirmed features. `before_cloud` is the cloud `report` validated
/// against, its points' indices unchanged.
ImageTrackingReport ConfirmFoundBefore(const TrackedView& after, const StereoGeometry& before,
                                       FeatureCloud& before_cloud, const StereoMatchOptions& stereo,
                                       const ImageTrackingOptions& options, ValidationReport& report);

}  // namespace saccade
