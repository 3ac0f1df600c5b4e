#pragma once
// Accumulation of the confirmed features of one object over the teacher's moves (the paper's
// section II, "feature accumulation", and section VI: the representation is built from the
// features confirmed over several snapshots). One AccumulatedObject per representation
// (peripheral, foveal RBMF, foveal SFF).
//
// A feature is followed from push to push: the feature after one move is, by index, the feature
// before the next (the same point cloud), so a confirmed match whose "before" point already
// carries a feature continues it; a confirmed match of an untracked point starts a new feature,
// unless a feature of the object stands within `merge_radius` of it (in the object's frame) with
// a similar descriptor (the same point, found again after its track was lost); a feature that
// another point of the same view carries is not that point, however close. Positions are kept
// in the object's frame, that is the world frame of the first view moved by the object's
// estimated motions since. A feature that no point of a new view carries is looked for where the
// object's pose puts it (`Reacquire`): the representation is a model followed from view to view,
// not only the matches of the last move.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/geometry/rigid.h"
#include "engine/util/option_fields.h"
#include "engine/validation/validation.h"

namespace saccade {

struct AccumulationOptions {
  double merge_radius = 0.005;             ///< metres, in the object's frame
  double merge_descriptor_distance = 250;  ///< SIFT L2 distance
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("merge_radius", o.merge_radius, Range::AtLeast(0),
            "metres, in the object's frame, of one feature seen again");
    v.Field("merge_descriptor_distance", o.merge_descriptor_distance, Range::AtLeast(0),
            "SIFT L2 distance of one feature seen again");
  }
};

/// One feature of the object.
struct ObjectFeature {
  Eigen::Vector3d in_object = Eigen::Vector3d::Zero();  ///< position in the object's frame (latest)
  cv::Mat descriptor;                                   ///< 1 x 128, CV_32F (latest observation)
  cv::Point2f image;                                    ///< left image position (latest observation)
  int first_view = 0, last_view = 0;                    ///< views (0 = before the first move) it was seen in
  int observations = 0;
};

/// What one view (the cloud after a validated move, or before the first) contributed.
struct AccumulatedView {
  int view = 0;               ///< 0 before the first move, k after move k
  std::vector<int> features;  ///< feature ids seen in it
};

class AccumulatedObject {
 public:
  explicit AccumulatedObject(AccumulationOptions options = {});

  /// Adds the confirmed matches of one validation. `object_from_world_before/after` place the
  /// two clouds' world points in the object's frame; `view` is the number of the move.
  void Add(const FeatureCloud& before, const FeatureCloud& after, const std::vector<FeatureMatch>& confirmed,
           const Isometry3d& object_from_world_before, const Isometry3d& object_from_world_after, int view);

  /// The same object seen in a new cloud without having moved (after a saccade): `matches` maps
  /// points of the cloud the features are tracked in to points of the new one.
  void Reindex(const std::vector<FeatureMatch>& matches);

  /// The object's features that no point of the current cloud carries, looked for in `cloud` (the
  /// new current cloud, whose points `Add` or `Reindex` already placed) where `world_from_object`
  /// puts them: guided matching, a looser descriptor test under a tight geometric gate
  /// (`options`), one feature per point. A feature lost by a move (its match refused by the ratio
  /// test or the RBMF's sample), by a saccade or by leaving the view is found again when it comes
  /// back, instead of a new feature starting in its place. Returns how many were found.
  int Reacquire(const FeatureCloud& cloud, const Isometry3d& world_from_object, const GuidedMatchOptions& options,
                int view);

  /// Points of the current cloud that carry a feature of the object.
  std::vector<int> TrackedPoints() const;
  /// (point of the current cloud, feature id) of every tracked feature.
  const std::vector<std::pair<int, int>>& Tracked() const { return tracked_; }

  const std::vector<ObjectFeature>& Features() const { return features_; }
  const std::vector<AccumulatedView>& Views() const { return views_; }
  size_t size() const { return features_.size(); }

 private:
  /// The feature a confirmed point without a track is: a feature within `merge_radius` with a
  /// similar descriptor that `in_view` does not mark (one already at another point of the view),
  /// or a new one.
  int FindOrCreate(const FeatureCloud& cloud, int point, const Eigen::Vector3d& in_object, int view,
                   const std::vector<char>& in_view);

  AccumulationOptions options_;
  std::vector<ObjectFeature> features_;
  std::vector<AccumulatedView> views_;
  std::vector<std::pair<int, int>> tracked_;  ///< (point of the current cloud, feature id)
};

}  // namespace saccade
