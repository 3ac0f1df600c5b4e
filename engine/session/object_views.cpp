#include "engine/session/object_views.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "engine/features/features.h"
#include "engine/hypotheses/parallax.h"
#include "engine/recognition/image_views.h"

namespace saccade {
namespace {

cv::Vec3b ColourAt(const cv::Mat& bgr, const cv::Point2f& p) {
  if (bgr.empty() || bgr.type() != CV_8UC3) return {};
  const int x = std::clamp(static_cast<int>(p.x + 0.5f), 0, bgr.cols - 1);
  const int y = std::clamp(static_cast<int>(p.y + 0.5f), 0, bgr.rows - 1);
  return bgr.at<cv::Vec3b>(y, x);
}

/// The largest outer contour of `mask`, simplified to within 1.5 pixels.
std::vector<cv::Point2f> Outline(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
    return cv::contourArea(a) < cv::contourArea(b);
  });
  std::vector<cv::Point2f> out;
  if (largest == contours.end()) return out;
  std::vector<cv::Point> simple;
  cv::approxPolyDP(*largest, simple, 1.5, true);
  for (const cv::Point& p : simple) out.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  return out;
}

/// The mean of the views' hue histograms (those that have one), normalised.
std::vector<float> MeanHue(const std::vector<const LearnedView*>& views) {
  std::vector<float> mean;
  for (const LearnedView* v : views) {
    if (v->hue.empty()) continue;
    if (mean.empty()) mean.assign(v->hue.size(), 0.0f);
    for (size_t i = 0; i < v->hue.size() && i < mean.size(); ++i) mean[i] += v->hue[i];
  }
  float total = 0;
  for (float h : mean) total += h;
  if (total > 0)
    for (auto& h : mean) h /= total;
  return mean;
}

}  // namespace

LearnedView MaskView(const cv::Mat& left, const cv::Mat& mask, const StereoGeometry& stereo, const PlaneModel& table,
                     const Eigen::Vector3d& at, const Isometry3d& object_from_world, int step, const SegmentGrid& grid,
                     const HueOptions& hue) {
  const int area = cv::countNonZero(mask);
  const int grid_step =
      std::max(grid.step, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(area) / grid.max_points))));
  const FeatureSet points = DescribeGrid(left, mask, grid_step, grid.patch);
  LearnedView v;
  v.step = step;
  v.segment = true;
  v.descriptors = points.descriptors;
  for (const cv::KeyPoint& k : points.keypoints) {
    const Eigen::Vector3d x = OnUprightPlane(stereo, table.normal, at, k.pt).value_or(at);
    v.feature_ids.push_back(-1);
    v.image.push_back(k.pt);
    v.in_object.push_back((object_from_world * x).cast<float>());
    v.colour.push_back(ColourAt(left, k.pt));
  }
  v.hue = HueHistogram(left, mask, hue);
  if (v.image.size() >= 3) v.thumbnail = Thumbnail(left, v.image, hue.ellipse_sigmas);
  return v;
}

cv::Mat CarryMask(const cv::Mat& mask, const StereoGeometry& from, const StereoGeometry& to, const Eigen::Vector3d& up,
                  const Eigen::Vector3d& at) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const Isometry3d camera_from_world = to.world_from_left.inverse();
  std::vector<std::vector<cv::Point>> carried;
  for (const std::vector<cv::Point>& contour : contours) {
    std::vector<cv::Point> polygon;
    for (const cv::Point& p : contour) {
      const std::optional<Eigen::Vector3d> x = OnUprightPlane(from, up, at, cv::Point2d(p.x, p.y));
      if (!x) continue;
      const std::optional<Eigen::Vector2d> px = to.left.Project(camera_from_world * *x);
      if (px) polygon.emplace_back(static_cast<int>(std::lround(px->x())), static_cast<int>(std::lround(px->y())));
    }
    if (polygon.size() >= 3) carried.push_back(std::move(polygon));
  }
  if (carried.empty()) return {};
  cv::Mat out = cv::Mat::zeros(to.left.height(), to.left.width(), CV_8U);
  cv::fillPoly(out, carried, cv::Scalar(255));
  return out;
}

void AppendFeatures(const LearnedView& from, LearnedView* to) {
  if (from.descriptors.rows > 0) to->descriptors.push_back(from.descriptors);
  to->feature_ids.insert(to->feature_ids.end(), from.feature_ids.begin(), from.feature_ids.end());
  to->image.insert(to->image.end(), from.image.begin(), from.image.end());
  to->in_object.insert(to->in_object.end(), from.in_object.begin(), from.in_object.end());
  to->colour.insert(to->colour.end(), from.colour.begin(), from.colour.end());
}

LearnedView UnionOfViews(const std::vector<const LearnedView*>& views) {
  LearnedView out;
  out.segment = true;
  out.descriptors.create(0, 128, CV_32F);
  for (const LearnedView* v : views) {
    out.step = v->step;
    AppendFeatures(*v, &out);
  }
  out.hue = MeanHue(views);
  return out;
}

LearnedView MakeLearnedView(const AccumulatedObject& rep, const FeatureCloud& cloud, const cv::Mat& bgr,
                            const Isometry3d& object_from_world, int step, const HueOptions& hue) {
  LearnedView v;
  v.step = step;
  v.descriptors.create(0, cloud.descriptors.cols > 0 ? cloud.descriptors.cols : 128, CV_32F);
  for (const auto& [point, id] : rep.Tracked()) {
    const auto p = static_cast<size_t>(point);
    v.feature_ids.push_back(id);
    v.descriptors.push_back(cloud.descriptors.row(point));
    v.image.push_back(cloud.image[p]);
    v.in_object.push_back((object_from_world * cloud.world[p]).cast<float>());
    v.colour.push_back(ColourAt(bgr, cloud.image[p]));
  }
  if (!bgr.empty() && bgr.type() == CV_8UC3) {
    v.hue = HueHistogram(bgr, v.image, hue);
    v.thumbnail = Thumbnail(bgr, v.image, hue.ellipse_sigmas);
  }
  return v;
}

LearnedView AccumulatedFeatures(const AccumulatedObject& rep, const std::vector<const LearnedView*>& views) {
  LearnedView out;
  out.descriptors.create(0, 128, CV_32F);
  if (!views.empty()) out.step = views.back()->step;
  std::unordered_map<int, cv::Vec3b> colour;
  for (const LearnedView* v : views)
    for (size_t i = 0; i < v->feature_ids.size(); ++i) colour[v->feature_ids[i]] = v->colour[i];
  const auto& features = rep.Features();
  for (size_t id = 0; id < features.size(); ++id) {
    const ObjectFeature& f = features[id];
    if (f.descriptor.empty()) continue;
    out.feature_ids.push_back(static_cast<int>(id));
    out.descriptors.push_back(f.descriptor);
    out.image.push_back(f.image);
    out.in_object.push_back(f.in_object.cast<float>());
    const auto it = colour.find(static_cast<int>(id));
    out.colour.push_back(it == colour.end() ? cv::Vec3b() : it->second);
  }
  out.hue = MeanHue(views);
  return out;
}

Appearance DescribePoints(const Recogniser& recogniser, const FeatureCloud& cloud, const std::vector<int>& points,
                          const cv::Mat& bgr, const HueOptions& hue) {
  cv::Mat descriptors(0, cloud.descriptors.cols > 0 ? cloud.descriptors.cols : 128, CV_32F);
  std::vector<cv::Point2f> image;
  for (int p : points) {
    descriptors.push_back(cloud.descriptors.row(p));
    image.push_back(cloud.image[static_cast<size_t>(p)]);
  }
  std::vector<float> h;
  if (!bgr.empty() && bgr.type() == CV_8UC3) h = HueHistogram(bgr, image, hue);
  return Describe(recogniser.vocabulary, descriptors, std::move(h));
}

ViewState MakeView(const FeatureCloud& cloud, const std::vector<int>& hypothesis, const ValidationReport* report) {
  ViewState v;
  v.left_px = cloud.image;
  v.world = cloud.world;
  v.state.assign(cloud.size(), FeatureState::kOther);
  for (int i : hypothesis) v.state[static_cast<size_t>(i)] = FeatureState::kHypothesis;
  if (report) {
    for (const auto& m : report->candidates) v.state[static_cast<size_t>(m.after)] = FeatureState::kCandidate;
    for (const auto& m : report->confirmed) v.state[static_cast<size_t>(m.after)] = FeatureState::kConfirmed;
  }
  return v;
}

bool HasColourFovealPair(const CameraFrames& frames) {
  const cv::Mat& left = frames.Image(CameraId::kFovealLeft);
  const cv::Mat& right = frames.Image(CameraId::kFovealRight);
  return !left.empty() && !right.empty() && left.type() == CV_8UC3 && right.type() == CV_8UC3;
}

PlainSegment SegmentPlainObject(const CameraFrames& frames, const StereoGeometry& foveal, const PlaneModel& table,
                                const Eigen::Vector3d& at, const Isometry3d& object_from_world, int step,
                                const LearningOptions& options) {
  const cv::Mat& left = frames.Image(CameraId::kFovealLeft);
  const cv::Mat& right = frames.Image(CameraId::kFovealRight);
  const ParallaxSegment segment = SegmentAbovePlane(left, right, foveal, table, at, options.segment);
  PlainSegment out;
  if (!segment.found) {
    out.reason = segment.reason;
    return out;
  }
  out.outline = Outline(segment.mask);
  out.mask = segment.mask;
  out.view =
      MaskView(left, segment.mask, foveal, table, at, object_from_world, step, options.segment_grid, options.hue);
  return out;
}

}  // namespace saccade
