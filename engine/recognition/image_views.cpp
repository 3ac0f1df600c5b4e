#include "engine/recognition/image_views.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace saccade {

void ImageViewOptions::Check() const {
  points.Check();
  hue.Check();
  if (min_side < 0) throw std::invalid_argument("ImageViewOptions::min_side must not be negative");
}

ImageView ExtractImageView(const cv::Mat& image, const ImageViewOptions& options) {
  options.Check();
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw std::invalid_argument("photograph: an 8-bit grey or BGR image is needed");
  cv::Mat bgr;
  if (image.channels() == 1)
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  else
    bgr = image;
  const int side = std::min(bgr.cols, bgr.rows);
  double scale = 1;
  cv::Mat work = bgr;
  if (options.min_side > 0 && side < options.min_side) {
    scale = static_cast<double>(options.min_side) / side;
    cv::resize(bgr, work, cv::Size(), scale, scale, cv::INTER_CUBIC);
  }
  FeatureSet f = ExtractFeatures(work, options.points);
  ImageView view;
  view.descriptors = f.descriptors;
  view.image.reserve(f.keypoints.size());
  for (const auto& k : f.keypoints) {
    const cv::Point2f p(static_cast<float>((k.pt.x + 0.5) / scale - 0.5),
                        static_cast<float>((k.pt.y + 0.5) / scale - 0.5));
    view.image.push_back(p);
    const int x = std::clamp(static_cast<int>(p.x + 0.5f), 0, bgr.cols - 1);
    const int y = std::clamp(static_cast<int>(p.y + 0.5f), 0, bgr.rows - 1);
    view.colour.push_back(bgr.at<cv::Vec3b>(y, x));
  }
  view.hue = HueHistogram(bgr, view.image, options.hue);
  return view;
}

Appearance Describe(const Vocabulary& vocabulary, const cv::Mat& descriptors, std::vector<float> hue) {
  Appearance a;
  if (!vocabulary.empty()) a.bof = vocabulary.Histogram(descriptors);
  a.hue = std::move(hue);
  a.features = descriptors.rows;
  return a;
}

cv::Mat Thumbnail(const cv::Mat& bgr, const std::vector<cv::Point2f>& points, double sigmas, int max_side) {
  if (bgr.empty()) return {};
  cv::Rect box(0, 0, bgr.cols, bgr.rows);
  const FeatureEllipse e = EllipseOfPoints(points, sigmas);
  if (e.a > 0) {
    const cv::Rect r = cv::RotatedRect(cv::Point2f(static_cast<float>(e.center.x), static_cast<float>(e.center.y)),
                                       cv::Size2f(static_cast<float>(2 * e.a), static_cast<float>(2 * e.b)),
                                       static_cast<float>(e.angle * 180.0 / CV_PI))
                           .boundingRect();
    const cv::Rect clipped = r & box;
    if (clipped.area() > 0) box = clipped;
  }
  cv::Mat crop = bgr(box);
  const double s = std::min(1.0, static_cast<double>(max_side) / std::max(crop.cols, crop.rows));
  cv::Mat out;
  cv::resize(crop, out, cv::Size(), s, s, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  return out;
}

}  // namespace saccade
