#pragma once
// One look of the head: the stereo point cloud of a camera pair, and its object hypotheses
// (peripheral: surfaces and clusters; foveal: the whole cloud). This is what the session runs
// after every saccade and every move of the teacher.

#include <vector>

#include "engine/features/stereo_matcher.h"
#include "engine/hypotheses/hypotheses.h"

namespace saccade {

struct PerceptionOptions {
  InterestPointOptions points;
  StereoMatchOptions matching;
  HypothesisOptions hypotheses;
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Group("points", o.points);
    v.Group("matching", o.matching);
    v.Group("hypotheses", o.hypotheses);
  }
};

/// Features of both images, their matches and 3-D points (world frame).
struct StereoCloud {
  FeatureSet left, right;
  StereoMatchReport stereo;
  std::vector<Eigen::Vector3d> Points() const;  ///< world positions, one per match
  double ms = 0;
};

StereoCloud ComputeStereoCloud(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& geometry,
                               const PerceptionOptions& options);

struct PeripheralPerception {
  StereoCloud cloud;
  HypothesisReport hypotheses;  ///< point indices refer to cloud.stereo.matches
  double ms = 0;
};

struct FovealPerception {
  StereoCloud cloud;
  Hypothesis hypothesis;
  double ms = 0;
};

PeripheralPerception PerceivePeripheral(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& geometry,
                                        const PerceptionOptions& options);
FovealPerception PerceiveFoveal(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& geometry,
                                const PerceptionOptions& options);

}  // namespace saccade
