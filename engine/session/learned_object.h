#pragma once
// What a teaching session learns of an object: its representations (the paper's Table I), each
// the features accumulated over the validated moves, and the views the object was seen in.

#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/validation/accumulation.h"

namespace saccade {

/// The three representations of an object (the paper's Table I).
enum class Representation { kPeripheral = 0, kFovealRbmf = 1, kFovealSff = 2 };
constexpr int kNumRepresentations = 3;
const char* RepresentationName(Representation r);  ///< "peripheral", "foveal_rbmf", "foveal_sff"
/// The inverse of RepresentationName; nothing for any other name.
std::optional<Representation> RepresentationFromName(std::string_view name);

/// What a feature of a view is in the current step.
enum class FeatureState : uint8_t { kOther = 0, kHypothesis, kConfirmed, kCandidate };

/// A camera pair's point cloud as the snapshot shows it.
struct ViewState {
  std::vector<cv::Point2f> left_px;    ///< left image positions
  std::vector<Eigen::Vector3d> world;  ///< world positions
  std::vector<FeatureState> state;     ///< per point
};

/// The object in one view of one representation, after a validated move: the features it has
/// there (what the paper's per-view histograms are made of).
struct LearnedView {
  int step = 0;                            ///< the move
  std::vector<int> feature_ids;            ///< in the representation's AccumulatedObject
  cv::Mat descriptors;                     ///< CV_32F, one per feature
  std::vector<cv::Point2f> image;          ///< left image positions
  std::vector<Eigen::Vector3f> in_object;  ///< positions in the object's frame
  std::vector<cv::Vec3b> colour;           ///< BGR
  std::vector<float> hue;                  ///< hue histogram inside the features' ellipse
  cv::Mat thumbnail;                       ///< BGR
  /// A plain object's view: the grid of a segment (LearningOptions::segment_plain), not confirmed
  /// features (feature_ids are -1; in_object lies on the upright plane through the fixation).
  bool segment = false;
};

/// The result of a whole session, for each representation.
struct LearnedObject {
  std::array<AccumulatedObject, kNumRepresentations> representations;
  std::array<std::vector<LearnedView>, kNumRepresentations> views;  ///< per validated move
  /// Per move: whether it was validated (motion found and the foveal validation passed).
  std::vector<bool> validated;
  Isometry3d world_from_object = Isometry3d::Identity();  ///< the object's pose now
  const AccumulatedObject& Get(Representation r) const { return representations[static_cast<size_t>(r)]; }
  /// Whether any representation has a view (a validated move, or a plain object's segment).
  bool HasViews() const {
    for (const auto& v : views)
      if (!v.empty()) return true;
    return false;
  }
};

}  // namespace saccade
