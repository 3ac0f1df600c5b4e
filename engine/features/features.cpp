#include "engine/features/features.h"
#include "engine/util/timing.h"

#include <chrono>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace saccade {
namespace {}  // namespace

void InterestPointOptions::Check() const {
  CheckRanges(*this, "interest points: ");
  if (mser_max_area <= mser_min_area)
    throw std::invalid_argument("interest points: mser_max_area must exceed mser_min_area");
}

std::vector<cv::KeyPoint> DetectInterestPoints(const cv::Mat& gray, const InterestPointOptions& options) {
  options.Check();
  std::vector<cv::KeyPoint> out;
  const cv::Rect inside(options.border, options.border, gray.cols - 2 * options.border, gray.rows - 2 * options.border);
  if (inside.width <= 0 || inside.height <= 0) return out;
  if (options.harris_max_corners > 0) {
    std::vector<cv::Point2f> corners;
    cv::Mat mask(gray.size(), CV_8U, cv::Scalar(0));
    mask(inside).setTo(255);
    cv::goodFeaturesToTrack(gray, corners, options.harris_max_corners, options.harris_quality,
                            options.harris_min_distance, mask, options.harris_block_size, true, options.harris_k);
    if (!corners.empty()) {
      cv::cornerSubPix(gray, corners, cv::Size(3, 3), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.01));
    }
    for (const auto& c : corners) {
      if (inside.contains(cv::Point(static_cast<int>(c.x), static_cast<int>(c.y)))) {
        out.emplace_back(c, options.harris_size, -1.f, 0.f, 0, static_cast<int>(PointSource::kHarris));
      }
    }
  }
  if (options.use_mser) {
    const int f = options.mser_downsample;
    const double area_scale = static_cast<double>(f) * f;
    auto mser =
        cv::MSER::create(options.mser_delta, std::max(4, static_cast<int>(options.mser_min_area / area_scale)),
                         std::max(8, static_cast<int>(options.mser_max_area / area_scale)), options.mser_max_variation);
    cv::Mat small = gray;
    if (f > 1) cv::resize(gray, small, cv::Size(gray.cols / f, gray.rows / f), 0, 0, cv::INTER_AREA);
    std::vector<std::vector<cv::Point>> regions;
    std::vector<cv::Rect> boxes;
    mser->detectRegions(small, regions, boxes);
    std::vector<cv::KeyPoint> centres;
    for (const auto& region : regions) {
      cv::Point2d sum(0, 0);
      for (const auto& p : region) sum += cv::Point2d(p.x, p.y);
      // Centre in full-resolution pixels (downsampled pixel p covers f p .. f p + f - 1).
      const cv::Point2f centre(static_cast<float>(f * sum.x / region.size() + 0.5 * (f - 1)),
                               static_cast<float>(f * sum.y / region.size() + 0.5 * (f - 1)));
      if (!inside.contains(cv::Point(static_cast<int>(centre.x), static_cast<int>(centre.y)))) continue;
      const double full_area = static_cast<double>(region.size()) * area_scale;
      const float size = std::min(options.mser_max_size,
                                  std::max(options.harris_size, static_cast<float>(2.0 * std::sqrt(full_area / M_PI))));
      bool duplicate = false;
      for (const auto& c : centres) {
        const float dx = c.pt.x - centre.x, dy = c.pt.y - centre.y;
        if (dx * dx + dy * dy < options.mser_merge_distance * options.mser_merge_distance) {
          duplicate = true;
          break;
        }
      }
      if (!duplicate) centres.emplace_back(centre, size, -1.f, 0.f, 0, static_cast<int>(PointSource::kMser));
    }
    out.insert(out.end(), centres.begin(), centres.end());
  }
  return out;
}

void AssignSiftOctaves(std::vector<cv::KeyPoint>& keypoints) {
  // SIFT's keypoint size is twice the scale sigma (in image pixels); octave o, layer l of its
  // pyramid (3 layers per octave, base sigma 1.6) holds sigma = 1.6 * 2^(o + l/3).
  for (auto& k : keypoints) {
    const double sigma = std::max(1.6, 0.5 * k.size);
    int octave = static_cast<int>(std::floor(std::log2(sigma / 1.6)));
    octave = std::clamp(octave, 0, 5);
    int layer = static_cast<int>(std::lround(3.0 * std::log2(sigma / (1.6 * (1 << octave)))));
    layer = std::clamp(layer, 0, 3);
    k.octave = (octave & 255) | ((layer & 255) << 8);
    k.angle = 0.f;
  }
}

namespace {
cv::Ptr<cv::SIFT>& Sift() {
  static thread_local cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  return sift;
}

// Grey (and colour) of an 8-bit grey or BGR image into `f`.
void SetImages(const cv::Mat& image, FeatureSet& f) {
  if (image.empty()) throw std::invalid_argument("features: the image is empty");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw std::invalid_argument("features: expected an 8-bit grey or BGR image");
  }
  if (image.channels() == 3) {
    f.color = image;
    cv::cvtColor(image, f.gray, cv::COLOR_BGR2GRAY);
  } else {
    f.gray = image;
  }
}
}  // namespace

FeatureSet DescribeGrid(const cv::Mat& image, const cv::Mat& mask, int step, float size) {
  FeatureSet f;
  SetImages(image, f);
  if (mask.size() != image.size() || mask.type() != CV_8U)
    throw std::invalid_argument("features: the grid's mask must be 8-bit and of the image's size");
  if (step < 1 || !(size > 1)) throw std::invalid_argument("features: the grid needs step >= 1 and size > 1");
  const auto t0 = SteadyClock::now();
  cv::Mat inside;
  const int r = static_cast<int>(std::ceil(0.5 * size));
  cv::erode(mask, inside, cv::getStructuringElement(cv::MORPH_RECT, {2 * r + 1, 2 * r + 1}));
  for (int y = r; y < image.rows - r; y += step)
    for (int x = r; x < image.cols - r; x += step)
      if (inside.at<uint8_t>(y, x)) f.keypoints.emplace_back(cv::Point2f(x, y), size, -1.f, 0.f, 0, -1);
  const auto t1 = SteadyClock::now();
  AssignSiftOctaves(f.keypoints);
  if (!f.keypoints.empty())
    Sift()->compute(f.gray, f.keypoints, f.descriptors);
  else
    f.descriptors = cv::Mat(0, 128, CV_32F);
  f.detect_ms = MsBetween(t0, t1);
  f.describe_ms = MsBetween(t1, SteadyClock::now());
  return f;
}

FeatureSet ExtractFeatures(const cv::Mat& image, const InterestPointOptions& options) {
  FeatureSet f;
  SetImages(image, f);
  const auto t0 = SteadyClock::now();
  f.keypoints = DetectInterestPoints(f.gray, options);
  const auto t1 = SteadyClock::now();
  AssignSiftOctaves(f.keypoints);
  if (!f.keypoints.empty()) {
    Sift()->compute(f.gray, f.keypoints, f.descriptors);
  } else {
    f.descriptors = cv::Mat(0, 128, CV_32F);
  }
  f.detect_ms = MsBetween(t0, t1);
  f.describe_ms = MsBetween(t1, SteadyClock::now());
  return f;
}

}  // namespace saccade
