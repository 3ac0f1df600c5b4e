#pragma once
// Views of objects from photographs (`saccade db learn-images`): a photograph shows one object,
// so every feature in it counts as confirmed.

#include <opencv2/core.hpp>
#include <vector>

#include "engine/features/features.h"
#include "engine/recognition/recognition.h"

namespace saccade {

struct ImageViewOptions {
  InterestPointOptions points;
  /// A smaller photograph is enlarged (bicubic) until its shorter side has this many pixels, so
  /// that small images (COIL-100's are 128x128) give enough interest points. 0: never.
  int min_side = 256;
  HueOptions hue;
  void Check() const;
};

/// One photograph's confirmed features, in the photograph's own pixel coordinates.
struct ImageView {
  cv::Mat descriptors;             ///< CV_32F, one SIFT descriptor per row
  std::vector<cv::Point2f> image;  ///< positions
  std::vector<cv::Vec3b> colour;   ///< BGR at each position
  std::vector<float> hue;          ///< hue histogram inside the features' ellipse
};

/// Throws std::invalid_argument for an empty image or one that is not 8-bit grey or BGR.
ImageView ExtractImageView(const cv::Mat& image, const ImageViewOptions& options);

/// The appearance of confirmed features: the BoF histogram under `vocabulary` (none when it is
/// empty) and the given hue histogram.
Appearance Describe(const Vocabulary& vocabulary, const cv::Mat& descriptors, std::vector<float> hue);

/// A small picture of what the features cover: the bounding box of their ellipse, at most
/// `max_side` pixels.
cv::Mat Thumbnail(const cv::Mat& bgr, const std::vector<cv::Point2f>& points, double sigmas, int max_side = 96);

}  // namespace saccade
