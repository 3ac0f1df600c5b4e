#pragma once
// The views a session makes of the object: what it learns after a move (the features it tracks
// there, or a plain object's segment), what it recognises, and what the snapshot shows.

#include <optional>
#include <string>
#include <vector>

#include "engine/geometry/stereo.h"
#include "engine/recognition/recognition.h"
#include "engine/session/learning.h"

namespace saccade {

/// The object's features tracked in `cloud` (`bgr` is the cloud's left image).
LearnedView MakeLearnedView(const AccumulatedObject& rep, const FeatureCloud& cloud, const cv::Mat& bgr,
                            const Isometry3d& object_from_world, int step, const HueOptions& hue);

/// The object's accumulated features: every feature of `rep` that has a descriptor (its latest
/// descriptor, image position and position in the object's frame; its colour in the latest of
/// `views` that holds it) and the mean of the views' hue histograms.
LearnedView AccumulatedFeatures(const AccumulatedObject& rep, const std::vector<const LearnedView*>& views);

/// The appearance of `points` of `cloud` (`bgr` its left image).
Appearance DescribePoints(const Recogniser& recogniser, const FeatureCloud& cloud, const std::vector<int>& points,
                          const cv::Mat& bgr, const HueOptions& hue);

/// The view of a cloud with the hypothesis marked, and (when given) the confirmed and candidate
/// features of a validation whose "after" side is this cloud.
ViewState MakeView(const FeatureCloud& cloud, const std::vector<int>& hypothesis,
                   const ValidationReport* report = nullptr);

/// A plain object segmented where the head looks (LearningOptions::segment_plain).
struct PlainSegment {
  std::optional<LearnedView> view;   ///< the segment's grid of SIFT features and its hue
  std::vector<cv::Point2f> outline;  ///< the segment's outer contour (left foveal pixels)
  cv::Mat mask;                      ///< CV_8U, the left foveal image's size, 255 on the segment
  std::string reason;                ///< why there is none
};

/// The view of a plain object's pixels `mask` of the left image `left` of `stereo` (a segment, or
/// the part of one that moved with the teacher's move): SIFT on `grid` inside it, each point placed
/// on the upright plane through the fixation `at` that faces the camera (a segment has no depth of
/// its own), and its hue.
LearnedView MaskView(const cv::Mat& left, const cv::Mat& mask, const StereoGeometry& stereo, const PlaneModel& table,
                     const Eigen::Vector3d& at, const Isometry3d& object_from_world, int step, const SegmentGrid& grid,
                     const HueOptions& hue);

/// `mask` of the left image of `from` carried into the left image of `to` (another camera of the
/// same posture) across the upright plane through `at` that faces `from`'s left camera: each
/// outer contour's corners projected, the polygons filled. Empty when no corner projects.
cv::Mat CarryMask(const cv::Mat& mask, const StereoGeometry& from, const StereoGeometry& to, const Eigen::Vector3d& up,
                  const Eigen::Vector3d& at);

/// Appends the features of `from` (descriptors, ids, positions, colours) to `to`.
void AppendFeatures(const LearnedView& from, LearnedView* to);

/// The views together as one: their descriptors and positions, and the mean of their hue
/// histograms (a plain object's moved segments, accumulated over the moves).
LearnedView UnionOfViews(const std::vector<const LearnedView*>& views);

/// The plain object where the head looks at `at` in the foveal pair of `frames` (colour images),
/// against `table`, as the view of move `step`.
PlainSegment SegmentPlainObject(const CameraFrames& frames, const StereoGeometry& foveal, const PlaneModel& table,
                                const Eigen::Vector3d& at, const Isometry3d& object_from_world, int step,
                                const LearningOptions& options);

/// Whether both foveal images of `frames` are colour images (what segmenting needs).
bool HasColourFovealPair(const CameraFrames& frames);

}  // namespace saccade
