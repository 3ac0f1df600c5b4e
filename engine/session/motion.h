#pragma once
// Finding the object's motion after the teacher's move (docs/architecture.md, "The session's
// stages"): an ordered list of strategies, each given the same evidence (the views before the
// move and the grab right after it, in the same posture), the first that finds the object wins.
// The paper's tracking is the first two: the rigid body motion of the object's features in the
// foveal view, else in the peripheral view (section V-A). The others only say where the object
// went; the foveal validation after the saccade there must find the motion itself.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/geometry/head_model.h"
#include "engine/geometry/stereo.h"
#include "engine/hypotheses/change.h"
#include "engine/hypotheses/surfaces.h"
#include "engine/session/ports.h"
#include "engine/session/stage_time.h"
#include "engine/validation/validation.h"

namespace saccade {

/// What found where the object went.
enum class MotionSource {
  kNone = 0,     ///< nothing did: the move is not validated
  kFoveal,       ///< the foveal RBMF of the object's features (same posture)
  kPeripheral,   ///< the peripheral RBMF of the peripheral hypothesis (same posture)
  kChange,       ///< where the left peripheral image changed, placed on the table
  kWeakTracking  ///< a foveal motion that too few features follow to validate it
};
/// "none", "foveal", "peripheral", "change", "weak tracking".
const char* MotionSourceName(MotionSource source);
inline const char* Name(MotionSource source) { return MotionSourceName(source); }
/// The inverse of MotionSourceName (also "weak_tracking"); nothing for any other name.
std::optional<MotionSource> MotionSourceFromName(std::string_view name);
/// The sources a session tries, in this order, by default.
std::vector<MotionSource> DefaultMotionStrategies();
/// `strategies` without `source`.
std::vector<MotionSource> Without(std::vector<MotionSource> strategies, MotionSource source);
/// Whether `strategies` tries `source`.
bool Tries(const std::vector<MotionSource>& strategies, MotionSource source);

/// A strategy's result.
struct MotionEstimate {
  MotionSource source = MotionSource::kNone;
  /// The object's motion (world frame). With `where_only`, a translation that takes the object's
  /// old place to where it went: the foveal validation after the saccade finds the real motion.
  Isometry3d motion = Isometry3d::Identity();
  bool where_only = false;
  int support = 0;     ///< the features that follow the motion (tracking strategies)
  std::string reason;  ///< why not found (empty: the strategy has nothing to say)
  bool Found() const { return source != MotionSource::kNone; }
};

/// The options the strategies read (LearningOptions holds them).
struct MotionFindingOptions {
  const ValidationOptions* validation = nullptr;  ///< foveal tracking; motion limits
  const ValidationOptions* peripheral = nullptr;  ///< peripheral tracking
  const ChangeOptions* change = nullptr;
  std::optional<PlaneModel> table;  ///< the table seen last (world)
  int min_moved_points = 3;
  double max_posture_change = 1e-3;
  double lost_change_margin = 20;
};

/// What the strategies look at. The clouds and the foveal tracking after the move are computed on
/// first use (and timed into `timings`), so that a move found by the foveal tracking costs no
/// peripheral cloud.
class MoveEvidence {
 public:
  /// Computes the stereo cloud of a pair of `after` (foveal or peripheral), timed as `stage`.
  using CloudMaker = std::function<FeatureCloud(bool foveal, const char* stage)>;
  MoveEvidence(const CameraFrames& before, const CameraFrames& after, const FeatureCloud& foveal_before,
               const std::vector<int>& foveal_hypothesis, const FeatureCloud& peripheral_before,
               const std::vector<int>& peripheral_hypothesis, const Eigen::Vector3d& target,
               const StereoGeometry& peripheral_geometry, CloudMaker cloud, std::vector<StageTime>& timings);

  const CameraFrames& before;  ///< the frames before the move (the posture of the move)
  const CameraFrames& after;   ///< the grab right after it, same posture
  const FeatureCloud& foveal_before;
  const std::vector<int>& foveal_hypothesis;
  const FeatureCloud& peripheral_before;
  const std::vector<int>& peripheral_hypothesis;
  const Eigen::Vector3d target;              ///< where the object stood (the fixation point)
  const StereoGeometry peripheral_geometry;  ///< of `after`
  std::vector<StageTime>& timings;

  const FeatureCloud& FovealAfter();
  const FeatureCloud& PeripheralAfter();
  bool HasPeripheralAfter() const { return peripheral_after_.has_value(); }
  /// The foveal RBMF of the object's features into the view after the move (same posture).
  const ValidationReport& FovealTracking(const ValidationOptions& options);
  const std::optional<ValidationReport>& FovealTrackingIfMade() const { return foveal_tracking_; }
  /// The peripheral tracking, once a strategy made it.
  std::optional<ValidationReport> peripheral_tracking;
  /// The peripheral cloud after the move, when a strategy computed it (handed on to the steps
  /// after the move, which compute it otherwise).
  std::optional<FeatureCloud> TakePeripheralAfter() { return std::move(peripheral_after_); }

 private:
  CloudMaker cloud_;
  std::optional<FeatureCloud> foveal_after_, peripheral_after_;
  std::optional<ValidationReport> foveal_tracking_;
};

/// One way to find where the object went.
class MotionStrategy {
 public:
  virtual ~MotionStrategy() = default;
  virtual MotionSource Source() const = 0;
  virtual MotionEstimate Find(MoveEvidence& evidence, const MotionFindingOptions& options) const = 0;
};

/// The strategy of a source (kNone has none: throws std::invalid_argument).
std::unique_ptr<MotionStrategy> MakeMotionStrategy(MotionSource source);

/// The result of the whole search: the winning estimate, and why every strategy before it failed
/// ("foveal: ...; peripheral: ...; ...").
struct MotionFinding {
  MotionEstimate estimate;
  std::string why_not;
};

/// The largest joint difference between two postures (radians).
double PostureChange(const JointState& a, const JointState& b);
/// Whether two images can be compared pixel by pixel (`a` not empty, same size and type).
bool SameShape(const cv::Mat& a, const cv::Mat& b);
/// Where a changed region stands: on the table when there is one (RegionOnTable), else the
/// centroid of `points` of `cloud` when there are at least `min_points`.
std::optional<Eigen::Vector3d> PlaceChange(const ChangedRegion& region, const StereoGeometry& geometry,
                                           const std::optional<PlaneModel>& table, const FeatureCloud& cloud,
                                           const std::vector<int>& points, int min_points);

/// The component-wise median of `points` of `cloud` (world frame); nothing for no points.
std::optional<Eigen::Vector3d> MedianPoint(const FeatureCloud& cloud, const std::vector<int>& points);

/// Tries `strategies` in order; the first that finds the object wins.
MotionFinding FindMotion(const std::vector<MotionSource>& strategies, MoveEvidence& evidence,
                         const MotionFindingOptions& options);

}  // namespace saccade
