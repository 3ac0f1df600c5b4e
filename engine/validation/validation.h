#pragma once
// Validation of an object hypothesis after the teacher moved the object (the paper's section V).
//
// The hypothesis's features before the move are matched by their SIFT descriptors to the
// features of the cloud after the move (ratio test, one-to-one). Then either
// - the rigid body motion filter (RBMF): RANSAC over rigid motions fitted to 3 matched pairs
//   (Umeyama's least squares; a motion that moves nothing is refused as degenerate), refined on
//   all inliers, over the hypothesis's matches. The whole cloud is matched too: features of the
//   rest of the cloud that follow the motion become candidates, to be confirmed by the next move
//   (an object that the hypotheses split into pieces moves as one). The hypothesis is validated
//   when at least `min_hypothesis_support` of its own features follow one motion (its confirmed
//   features) and at least `min_confirmed` features follow it in all: three pairs always fit a
//   rigid motion, so the others are what verifies it. A hypothesis that spans two objects keeps
//   only the features of the one that moved;
// - or the static feature filter (SFF): with R_V, t_V the known change of viewpoint of the
//   camera (from the head's kinematics), a feature moved when ||x' - (R_V x + t_V)|| >= epsilon
//   (x, x' in the camera frame before and after; the paper's eq. 3). The moved features are the
//   confirmed ones; it assumes that the rest of the (foveal) view is static.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/geometry/rigid.h"
#include "engine/hypotheses/ransac.h"
#include "engine/hypotheses/surfaces.h"
#include "engine/util/option_fields.h"

namespace saccade {

struct StereoCloud;

/// A point cloud as validation sees it: per point, its position in the world and in the left
/// camera, its left image position and its SIFT descriptor.
struct FeatureCloud {
  std::vector<Eigen::Vector3d> world;
  std::vector<Eigen::Vector3d> in_camera;  ///< left camera frame
  std::vector<cv::Point2f> image;          ///< left image
  cv::Mat descriptors;                     ///< CV_32F, one row per point
  /// The grey images of the stereo pair it came from (the search of image_tracking.h looks in them).
  cv::Mat left_gray, right_gray;
  size_t size() const { return world.size(); }
  /// The matches of a stereo cloud, with the descriptors of their left points.
  static FeatureCloud FromStereo(const StereoCloud& cloud);
};

struct DescriptorMatchOptions {
  double ratio = 0.8;                    ///< Lowe's ratio test
  bool mutual = true;                    ///< each must be the other's best
  double max_descriptor_distance = 300;  ///< SIFT L2 distance above which nothing matches
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("ratio", o.ratio, Range{0, 1, true, false}, "Lowe's ratio test");
    v.Field("mutual", o.mutual, "each must be the other's best");
    v.Field("max_descriptor_distance", o.max_descriptor_distance, Range::Above(0),
            "SIFT L2 distance above which nothing matches");
  }
};

/// Guided matching (Hartley & Zisserman, "guided matching" after a robust fit): once the object's
/// motion is known, each feature before the move is looked for only near where the motion puts
/// it, so a looser descriptor test finds the features that the global ratio test loses to
/// similar-looking features elsewhere in the cloud.
struct GuidedMatchOptions {
  /// Re-match under the object's motion: the RBMF's (found by RANSAC), the SFF's (of the features
  /// that moved; it confirms those found that moved too). Off by default: the gate must be the
  /// depth's precision of the cloud matched (the session turns it on in the fovea with its own
  /// gate, LearningOptions::foveal_guided).
  bool enabled = false;
  double radius = 0.01;                  ///< metres around the predicted position
  double max_descriptor_distance = 300;  ///< SIFT L2 distance above which nothing matches
  double ratio = 0.8;                    ///< against the second-best feature within the radius
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("enabled", o.enabled, "match under the motion found (guided matching)");
    v.Field("radius", o.radius, Range::Above(0), "metres around the predicted position");
    v.Field("max_descriptor_distance", o.max_descriptor_distance, Range::Above(0),
            "SIFT L2 distance above which nothing matches");
    v.Field("ratio", o.ratio, Range{0, 1, true, false}, "against the second-best feature within the radius");
  }
};

struct FeatureMatch {
  int before = -1, after = -1;  ///< point indices in the clouds before and after the move
  float distance = 0;           ///< descriptor distance
};

/// Matches the rows of `before` (only those listed in `subset`, or all when it is empty) to the
/// rows of `after`.
std::vector<FeatureMatch> MatchFeatures(const cv::Mat& before, const cv::Mat& after, const std::vector<int>& subset,
                                        const DescriptorMatchOptions& options);

/// Matches the features of `before` listed in `subset` (all when empty) to those of `after` near
/// `motion * before.world` (one-to-one: of two claims on one feature, the better one wins).
std::vector<FeatureMatch> MatchGuided(const FeatureCloud& before, const std::vector<int>& subset,
                                      const FeatureCloud& after, const Isometry3d& motion,
                                      const GuidedMatchOptions& options);

/// A 3-D point before and after a motion.
struct PointPair {
  Eigen::Vector3d before, after;
};

/// RANSAC estimator of a rigid motion after = R before + t from three pairs.
struct RigidMotionEstimator {
  using Model = Isometry3d;
  using Datum = PointPair;
  static constexpr int kSampleSize = 3;
  double min_motion = 0.01;           ///< metres: motions that move every sample point less are refused
  double max_distance_change = 0.02;  ///< metres: a rigid motion keeps distances; samples that do not are refused
  bool Fit(const std::array<PointPair, 3>& sample, Isometry3d* motion) const;
  double Residual(const Isometry3d& motion, const PointPair& p) const;
  bool Refine(const std::vector<PointPair>& inliers, Isometry3d* motion) const;
};

struct RigidMotionOptions {
  RansacOptions ransac = DefaultRansac();
  /// metres: the inliers must move at least this much on average ("something moved"), and a
  /// feature that moved less is neither confirmed nor a candidate
  double min_motion = 0.01;
  void Check() const;
  static RansacOptions DefaultRansac();
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Group("ransac", o.ransac);
    v.Field("min_motion", o.min_motion, Range::AtLeast(0), "metres: a smaller motion is no move");
  }
};

struct RigidMotionReport {
  bool found = false;
  Isometry3d motion = Isometry3d::Identity();  ///< after = motion * before (world frame)
  std::vector<int> inliers;                    ///< indices into the pairs
  double rms = 0;                              ///< metres, over the inliers
  double mean_displacement = 0;                ///< metres, of the inliers
  int trials = 0;
  double ms = 0;
};

RigidMotionReport EstimateRigidMotion(const std::vector<PointPair>& pairs, const RigidMotionOptions& options);

enum class ValidationFilter { kRigidBodyMotion, kStaticFeature };
const char* FilterName(ValidationFilter filter);  ///< "rbmf", "sff"

struct ValidationOptions {
  DescriptorMatchOptions matching;
  GuidedMatchOptions guided;
  RigidMotionOptions rigid;
  double sff_epsilon = 0.01;  ///< metres: smallest displacement that means "moved"
  /// metres: a feature displaced more is a false match (a look-alike texture elsewhere), not a push;
  /// both filters ignore it. The teacher shifts an object by up to 10 cm and turns it by up to
  /// 20 degrees, which moves its features by up to about 14 cm.
  double max_motion = 0.15;
  int min_confirmed = 6;           ///< fewer features following the motion (hypothesis + candidates): not validated
  int min_hypothesis_support = 3;  ///< RBMF: and at least this many of them from the hypothesis
  /// RBMF: each feature of the hypothesis enters RANSAC with its this many nearest descriptors
  /// after the move (no ratio test), and the motion chooses among them: under it each feature is
  /// matched again where it went (guided matching, with its ratio test), and one that this refuses
  /// keeps its nearest candidate that the motion fits (an inlier: it moves with the object). For
  /// hypotheses of a few features at low resolution, whose descriptors change with the background
  /// behind them.
  int candidates_per_feature = 1;
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Group("matching", o.matching);
    v.Group("guided", o.guided);
    v.Group("rigid", o.rigid);
    v.Field("sff_epsilon", o.sff_epsilon, Range::Above(0), "metres a static feature may seem to move");
    v.Field("max_motion", o.max_motion, "metres: a larger motion is no move of the teacher");
    v.Field("min_confirmed", o.min_confirmed, Range::AtLeast(1),
            "fewer features following the motion (hypothesis + candidates)");
    v.Field("min_hypothesis_support", o.min_hypothesis_support, Range::AtLeast(1),
            "RBMF: hypothesis features a motion needs");
    v.Field("candidates_per_feature", o.candidates_per_feature, Range{1, 20},
            "RBMF: candidates per hypothesis feature");
  }
};

struct ValidationReport {
  ValidationFilter filter = ValidationFilter::kRigidBodyMotion;
  bool validated = false;
  std::string reason;                          ///< why not (empty when validated)
  int hypothesis_features = 0;                 ///< features of the hypothesis before the move
  int matched = 0;                             ///< of them, matched after the move
  Isometry3d motion = Isometry3d::Identity();  ///< RBMF: the object's motion in the world frame
  std::vector<FeatureMatch> confirmed;         ///< hypothesis features that moved with the object
  std::vector<FeatureMatch> candidates;        ///< RBMF: other features that moved the same way
  bool under_known_motion = false;             ///< by ValidateUnderMotion (the motion came from elsewhere)
  /// RBMF: features of the hypothesis that followed `motion`, also when too few to validate it
  /// (`confirmed` is empty then); 0 when no motion was found.
  int support = 0;
  double match_ms = 0, filter_ms = 0;
};

/// Validates the hypothesis (point indices of `before`) against the cloud after the move.
/// `after_from_before_camera` is the change of viewpoint of the left camera (the SFF needs it;
/// the RBMF works in the world frame and ignores it). `all_matches`, when given, are the matches
/// of all of `before` to `after` (MatchFeatures without a subset, options.matching) that the
/// caller already has: the RBMF uses them as they are, the SFF those of the hypothesis (which
/// equals matching the hypothesis alone when the hypothesis is the whole cloud).
ValidationReport ValidateHypothesis(const FeatureCloud& before, const std::vector<int>& hypothesis,
                                    const FeatureCloud& after, ValidationFilter filter,
                                    const Isometry3d& after_from_before_camera, const ValidationOptions& options,
                                    const std::vector<FeatureMatch>* all_matches = nullptr);

/// The rigid body motion filter when the object's motion is already known (found in the other
/// camera pair, or by tracking): the features are matched under `motion` (guided matching), the
/// motion is refined on the hypothesis's features that follow it, and they and the candidates are
/// classified as by `ValidateHypothesis`. The report's `motion` is the refined one.
ValidationReport ValidateUnderMotion(const FeatureCloud& before, const std::vector<int>& hypothesis,
                                     const FeatureCloud& after, const Isometry3d& motion,
                                     const ValidationOptions& options);

/// The plane through the points of `cloud` near `prior` (within `threshold` of it): `prior`'s
/// normal, at their median offset; nothing when fewer than `min_points` are near it. The table
/// found in the peripheral view, placed as precisely as the foveal cloud places its texture.
std::optional<PlaneModel> PlaneInCloud(const FeatureCloud& cloud, const PlaneModel& prior, double threshold,
                                       int min_points);

/// Drops from `report` the confirmed features and candidates whose point after the move lies
/// within `band` of `plane` (`after` is the cloud after the move).
void DropOnPlane(const FeatureCloud& after, const PlaneModel& plane, double band, ValidationReport& report);

}  // namespace saccade
