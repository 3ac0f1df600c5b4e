#pragma once
// Interest points and descriptors (the paper's section III.A): Harris corners, which sit on
// textured parts, and the centres of maximally stable extremal regions (MSER), which balance them
// on less textured parts; SIFT descriptors computed at those points.
//
// Harris: Harris & Stephens 1988 via cv::goodFeaturesToTrack, refined to sub-pixel positions.
// MSER: Matas et al. 2002 via cv::MSER::detectRegions (about 8x faster than MSER::detect); a
// region becomes a point at its centroid, with a scale from its area.
// SIFT: Lowe 2004 via cv::SIFT::compute at the given points, upright (angle 0: stereo pairs and
// small object rotations need no rotation invariance). Each point is assigned the pyramid octave
// and layer that match its scale, as SIFT's own detector does, so that large MSER regions are
// described on downsampled octaves instead of full-resolution windows hundreds of pixels wide.

#include <opencv2/core.hpp>
#include <vector>
#include "engine/util/option_fields.h"

namespace saccade {

enum class PointSource : int { kHarris = 0, kMser = 1 };

struct InterestPointOptions {
  int harris_max_corners = 2000;   ///< at most this many corners per image
  double harris_quality = 0.0008;  ///< minimum corner response relative to the strongest
  double harris_min_distance = 4;  ///< pixels between corners
  int harris_block_size = 3;       ///< neighbourhood of the structure tensor
  double harris_k = 0.04;          ///< Harris detector free parameter
  float harris_size = 8.0f;        ///< descriptor scale (SIFT keypoint size) at a corner, pixels
  bool use_mser = true;            ///< add MSER centres
  int mser_delta = 5;              ///< MSER stability step (grey levels)
  int mser_min_area = 30;          ///< pixels (of the full-resolution image)
  /// MSER runs on the image downsampled by this factor (1 or 2): regions of at least a few pixels
  /// survive halving, and MSER is the costliest detector (18 of 32 ms per 640x480 image).
  int mser_downsample = 2;
  int mser_max_area = 6000;         ///< pixels
  double mser_max_variation = 0.2;  ///< MSER maximal relative area variation
  float mser_max_size = 48.0f;      ///< cap on an MSER point's descriptor scale, pixels
  double mser_merge_distance = 2;   ///< centres of nested regions closer than this are one point
  int border = 8;                   ///< pixels at the image border without points
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("harris_max_corners", o.harris_max_corners, Range::AtLeast(0), "at most this many corners per image");
    v.Field("harris_quality", o.harris_quality, Range{0, 1, true, true},
            "minimum corner response relative to the strongest");
    v.Field("harris_min_distance", o.harris_min_distance, Range::AtLeast(0), "pixels between corners");
    v.Field("harris_block_size", o.harris_block_size, Range::AtLeast(2), "neighbourhood of the structure tensor");
    v.Field("harris_k", o.harris_k, "Harris detector free parameter");
    v.Field("harris_size", o.harris_size, Range::Above(1), "descriptor scale (SIFT keypoint size) at a corner, pixels");
    v.Field("use_mser", o.use_mser, "add MSER centres");
    v.Field("mser_delta", o.mser_delta, Range::AtLeast(1), "MSER stability step (grey levels)");
    v.Field("mser_min_area", o.mser_min_area, Range::AtLeast(1), "pixels of the smallest MSER (full resolution)");
    v.Field("mser_downsample", o.mser_downsample, Range{1, 2},
            "MSER runs on the image downsampled by this factor (1 or 2)");
    v.Field("mser_max_area", o.mser_max_area, "pixels of the largest MSER");
    v.Field("mser_max_variation", o.mser_max_variation, Range::Above(0), "MSER maximal relative area variation");
    v.Field("mser_max_size", o.mser_max_size, "cap on an MSER point's descriptor scale, pixels");
    v.Field("mser_merge_distance", o.mser_merge_distance, "centres of nested regions closer than this are one point");
    v.Field("border", o.border, Range::AtLeast(0), "pixels at the image border without points");
  }
};

/// Harris corners and MSER centres of a grey image, as keypoints (class_id = PointSource).
std::vector<cv::KeyPoint> DetectInterestPoints(const cv::Mat& gray, const InterestPointOptions& options);

/// Features of one image: points, their SIFT descriptors (CV_32F, one row each) and the grey
/// image they came from (kept for patch correlation).
struct FeatureSet {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  cv::Mat gray;
  cv::Mat color;  ///< BGR, for the colour of triangulated points (may be empty)
  double detect_ms = 0, describe_ms = 0;
};

/// Detects interest points and computes their SIFT descriptors. `image` is BGR or grey, 8-bit.
/// Throws std::invalid_argument for an empty image or one of another type.
FeatureSet ExtractFeatures(const cv::Mat& image, const InterestPointOptions& options);

/// SIFT descriptors on a grid inside `mask` (CV_8U, the image's size, non-zero inside): the
/// appearance of a plain surface, where interest points are too few. A point every `step`
/// pixels whose `size`-pixel patch lies inside the mask (the mask eroded by half the patch).
/// Throws std::invalid_argument for an empty image, a mask of another size, or step < 1.
FeatureSet DescribeGrid(const cv::Mat& image, const cv::Mat& mask, int step, float size);

/// Sets each keypoint's SIFT octave/layer from its size (see the comment above).
void AssignSiftOctaves(std::vector<cv::KeyPoint>& keypoints);

}  // namespace saccade
