#include "engine/hypotheses/moved_segment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace saccade {
namespace {

/// GrabCut over the segment's box and its surroundings: the core of the changed pixels is the
/// object, the surroundings are not, and the colour models decide the rest of the segment.
cv::Mat CompleteByColour(const cv::Mat& segment, const cv::Mat& changed, const cv::Mat& before,
                         const MovedSegmentOptions& options) {
  const cv::Rect image(0, 0, before.cols, before.rows);
  cv::Rect box = cv::boundingRect(segment);
  box = cv::Rect(box.x - options.margin, box.y - options.margin, box.width + 2 * options.margin,
                 box.height + 2 * options.margin) &
        image;
  cv::Mat labels(box.size(), CV_8U, cv::Scalar(cv::GC_BGD));
  // The unchanged rest starts as probably not the object: the colours of a neighbour the segment
  // joined are there, and the object's own colours are in the changed pixels. A thin band of
  // changed pixels may be a neighbour the object now hides (or a shadow on it): only the changed
  // region's core is the object for sure.
  labels.setTo(cv::GC_PR_BGD, segment(box));
  labels.setTo(cv::GC_PR_FGD, changed(box));
  cv::Mat core;
  cv::erode(changed, core, cv::getStructuringElement(cv::MORPH_ELLIPSE, {options.sure_core, options.sure_core}));
  labels.setTo(cv::GC_FGD, core(box));
  if (cv::countNonZero(labels == cv::GC_BGD) == 0 || cv::countNonZero(core) == 0)
    return changed.clone();  // no surroundings to model, or no core
  // GrabCut's cost grows with the pixels: a large box is shrunk to about `max_pixels`.
  const double shrink = std::sqrt(static_cast<double>(box.area()) / options.max_pixels);
  cv::Mat roi = before(box).clone();
  cv::Mat small_labels = labels;
  if (shrink > 1) {
    const cv::Size size(std::max(1, static_cast<int>(box.width / shrink)),
                        std::max(1, static_cast<int>(box.height / shrink)));
    cv::resize(before(box), roi, size, 0, 0, cv::INTER_AREA);
    cv::resize(labels, small_labels, size, 0, 0, cv::INTER_NEAREST);
  }
  // GrabCut seeds its colour models by k-means on the thread's random generator: a fixed seed
  // makes the part the same whatever ran before it (a replay gives the same views).
  cv::RNG& rng = cv::theRNG();
  const uint64 state = rng.state;
  rng.state = 0x5ACCADE;
  cv::Mat background_model, foreground_model;
  cv::grabCut(roi, small_labels, cv::Rect(), background_model, foreground_model, options.iterations,
              cv::GC_INIT_WITH_MASK);
  rng.state = state;
  cv::Mat object = (small_labels == cv::GC_FGD) | (small_labels == cv::GC_PR_FGD);
  if (shrink > 1) cv::resize(object, object, box.size(), 0, 0, cv::INTER_NEAREST);
  cv::Mat out = cv::Mat::zeros(before.size(), CV_8U);
  object.copyTo(out(box));
  return out & segment;
}

/// The connected parts of `mask` that hold a pixel of `sure`.
cv::Mat PartsHolding(const cv::Mat& mask, const cv::Mat& sure) {
  cv::Mat components;
  const int n = cv::connectedComponents(mask, components, 8, CV_32S);
  std::vector<uchar> keep(static_cast<size_t>(n), 0);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (sure.at<uchar>(y, x)) keep[static_cast<size_t>(components.at<int>(y, x))] = 1;
  keep[0] = 0;
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8U);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (keep[static_cast<size_t>(components.at<int>(y, x))]) out.at<uchar>(y, x) = 255;
  return out;
}

}  // namespace

void MovedSegmentOptions::Check() const {
  change.Check();
  CheckRanges(*this, "moved segment: ");
}

MovedSegment MovedPartOfSegment(const cv::Mat& segment, const cv::Mat& before, const cv::Mat& after,
                                const MovedSegmentOptions& options) {
  options.Check();
  if (segment.empty() || segment.type() != CV_8U) throw std::invalid_argument("moved segment: no 8-bit mask");
  if (segment.size() != before.size()) throw std::invalid_argument("moved segment: the mask is not the image's size");
  const cv::Mat changed = ChangedPixels(before, after, options.change);
  const cv::Mat sure = changed & segment;
  MovedSegment out;
  const int area = cv::countNonZero(segment);
  const int moved = cv::countNonZero(sure);
  out.moved = area > 0 ? static_cast<double>(moved) / area : 0.0;
  if (area == 0 || out.moved < options.min_moved) {
    char text[160];
    std::snprintf(text, sizeof text, "%.0f %% of the segment changed with the move (at least %.0f %% needed)",
                  100 * out.moved, 100 * options.min_moved);
    out.reason = text;
    return out;
  }
  out.mask = options.complete ? PartsHolding(CompleteByColour(segment, sure, before, options), sure) : sure;
  out.area = cv::countNonZero(out.mask);
  if (out.area < options.min_area) {
    out.reason = "the part of the segment that moved has " + std::to_string(out.area) + " pixels (at least " +
                 std::to_string(options.min_area) + " needed)";
    return out;
  }
  out.found = true;
  return out;
}

}  // namespace saccade
