#include "engine/hypotheses/perception.h"
#include "engine/util/parallel.h"
#include "engine/util/timing.h"

#include <chrono>

namespace saccade {
void PerceptionOptions::Check() const {
  points.Check();
  matching.Check();
  hypotheses.Check();
}

std::vector<Eigen::Vector3d> StereoCloud::Points() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(stereo.matches.size());
  for (const auto& m : stereo.matches) out.push_back(m.point_in_world);
  return out;
}

StereoCloud ComputeStereoCloud(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& geometry,
                               const PerceptionOptions& options) {
  options.Check();
  const auto t0 = SteadyClock::now();
  StereoCloud cloud;
  // The two images' features are independent: one thread each.
  RunBoth([&] { cloud.left = ExtractFeatures(left, options.points); },
          [&] { cloud.right = ExtractFeatures(right, options.points); });
  cloud.stereo = MatchStereo(cloud.left, cloud.right, geometry, options.matching);
  cloud.ms = MsSince(t0);
  return cloud;
}

PeripheralPerception PerceivePeripheral(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& geometry,
                                        const PerceptionOptions& options) {
  const auto t0 = SteadyClock::now();
  PeripheralPerception p;
  p.cloud = ComputeStereoCloud(left, right, geometry, options);
  p.hypotheses = GenerateHypotheses(p.cloud.Points(), options.hypotheses);
  p.ms = MsSince(t0);
  return p;
}

FovealPerception PerceiveFoveal(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& geometry,
                                const PerceptionOptions& options) {
  const auto t0 = SteadyClock::now();
  FovealPerception f;
  f.cloud = ComputeStereoCloud(left, right, geometry, options);
  f.hypothesis = FovealHypothesis(f.cloud.Points());
  f.ms = MsSince(t0);
  return f;
}

}  // namespace saccade
