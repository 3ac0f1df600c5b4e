#include "engine/session/motion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/session/point_sets.h"
#include "engine/util/name_table.h"
#include "engine/util/timing.h"

namespace saccade {
namespace {

constexpr NamedValue<MotionSource> kMotionSources[] = {{MotionSource::kNone, "none"},
                                                       {MotionSource::kFoveal, "foveal"},
                                                       {MotionSource::kPeripheral, "peripheral"},
                                                       {MotionSource::kChange, "change"},
                                                       {MotionSource::kWeakTracking, "weak tracking"}};

MotionEstimate Found(MotionSource source, const Isometry3d& motion, bool where_only, int support) {
  MotionEstimate e;
  e.source = source;
  e.motion = motion;
  e.where_only = where_only;
  e.support = support;
  return e;
}

MotionEstimate NotFound(std::string reason) {
  MotionEstimate e;
  e.reason = std::move(reason);
  return e;
}

/// The paper's tracking in the foveal view: the object's features, while it is still there
/// (they are many and precise).
class FovealTracking final : public MotionStrategy {
 public:
  MotionSource Source() const override { return MotionSource::kFoveal; }
  MotionEstimate Find(MoveEvidence& evidence, const MotionFindingOptions& options) const override {
    const ValidationReport& tracking = evidence.FovealTracking(*options.validation);
    if (tracking.validated) return Found(Source(), tracking.motion, false, tracking.support);
    return NotFound("foveal: " + tracking.reason);
  }
};

/// The paper's tracking in the peripheral view: the peripheral hypothesis (section V-A).
class PeripheralTracking final : public MotionStrategy {
 public:
  MotionSource Source() const override { return MotionSource::kPeripheral; }
  MotionEstimate Find(MoveEvidence& evidence, const MotionFindingOptions& options) const override {
    const FeatureCloud& after = evidence.PeripheralAfter();
    const auto t0 = SteadyClock::now();
    evidence.peripheral_tracking =
        ValidateHypothesis(evidence.peripheral_before, evidence.peripheral_hypothesis, after,
                           ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), *options.peripheral);
    evidence.timings.push_back({"peripheral validation", MsSince(t0), false});
    const ValidationReport& report = *evidence.peripheral_tracking;
    if (report.validated) return Found(Source(), report.motion, false, report.support);
    return NotFound("peripheral: " + report.reason);
  }
};

/// Where the left peripheral image changed around where the object stood (the head did not
/// move): a region that reaches the object's place holds the place it left (and, after a short
/// move, the place it went to as well); a region away from it, within the largest motion the
/// validation accepts, is where it went after a long one, and counts only when the object's place
/// changed too.
class ImageChange final : public MotionStrategy {
 public:
  MotionSource Source() const override { return MotionSource::kChange; }
  MotionEstimate Find(MoveEvidence& evidence, const MotionFindingOptions& options) const override {
    const auto t0 = SteadyClock::now();
    std::string why;
    const std::optional<Eigen::Vector3d> went = WhereItWent(evidence, options, &why);
    evidence.timings.push_back({"change", MsSince(t0), false});
    if (!went) return NotFound(why);
    return Found(Source(), Isometry3d(Eigen::Translation3d(*went - evidence.target)), true, 0);
  }

 private:
  static std::optional<Eigen::Vector3d> WhereItWent(MoveEvidence& e, const MotionFindingOptions& options,
                                                    std::string* why) {
    const cv::Mat& before_left = e.before.Image(CameraId::kPeripheralLeft);
    const cv::Mat& after_left = e.after.Image(CameraId::kPeripheralLeft);
    if (!SameShape(before_left, after_left) ||
        PostureChange(e.before.joints, e.after.joints) > options.max_posture_change) {
      *why = "the views before and after the move cannot be compared";
      return std::nullopt;
    }
    const std::vector<ChangedRegion> regions = ChangedRegions(before_left, after_left, *options.change);
    if (!regions.front().found) {
      *why = "nothing changed in the image (" + std::to_string(regions.front().changed_pixels) + " changed pixels)";
      return std::nullopt;
    }
    std::optional<Eigen::Vector3d> left_from, went_to;
    for (const ChangedRegion& r : regions) {  // largest first
      const std::optional<Eigen::Vector3d> at = Place(e, options, r);
      if (!at || (*at - e.target).norm() > options.validation->max_motion) continue;
      if (ReachesTarget(e, options, r)) {
        if (!left_from) left_from = at;
      } else if (!went_to) {
        went_to = at;
      }
    }
    if (!left_from && !went_to) {
      *why = "no change in the image near where the object stood could be placed";
      return std::nullopt;
    }
    std::optional<Eigen::Vector3d> where = left_from && went_to ? went_to : left_from;
    if (!where) *why = "the image changed away from where the object stood, not where it stood";
    return where;
  }

  /// On the table, or (without one) at the centroid of the peripheral points in the region
  /// when a strategy before computed the peripheral cloud.
  static std::optional<Eigen::Vector3d> Place(MoveEvidence& e, const MotionFindingOptions& options,
                                              const ChangedRegion& region) {
    if (!options.table && !e.HasPeripheralAfter()) return std::nullopt;
    if (options.table)
      return PlaceChange(region, e.peripheral_geometry, options.table, {}, {}, options.min_moved_points);
    const FeatureCloud& cloud = e.PeripheralAfter();
    return PlaceChange(region, e.peripheral_geometry, options.table, cloud, PointsInMask(cloud, region.mask),
                       options.min_moved_points);
  }

  /// Whether the region's box, widened by `lost_change_margin` pixels, holds where the object stood.
  static bool ReachesTarget(const MoveEvidence& e, const MotionFindingOptions& options, const ChangedRegion& r) {
    const StereoGeometry& g = e.peripheral_geometry;
    const auto stood = g.left.Project(g.world_from_left.inverse() * e.target);
    const double m = options.lost_change_margin;
    return stood && stood->x() >= r.box.x - m && stood->y() >= r.box.y - m && stood->x() <= r.box.x + r.box.width + m &&
           stood->y() <= r.box.y + r.box.height + m;
  }
};

/// A foveal tracking that found a motion (at least `min_hypothesis_support` features follow it,
/// moving the fixation point by `min_motion` to `max_motion`) that too few features follow to
/// validate it (a small object's few features): only where it puts the object is used.
class WeakTracking final : public MotionStrategy {
 public:
  MotionSource Source() const override { return MotionSource::kWeakTracking; }
  MotionEstimate Find(MoveEvidence& evidence, const MotionFindingOptions& options) const override {
    const ValidationOptions& v = *options.validation;
    const ValidationReport& tracking = evidence.FovealTracking(v);
    if (tracking.validated || tracking.support < v.min_hypothesis_support) return NotFound("");
    const Eigen::Vector3d& at = evidence.target;
    const double shift = (tracking.motion * at - at).norm();
    if (shift < v.rigid.min_motion || shift > v.max_motion) return NotFound("");
    return Found(Source(), Isometry3d(Eigen::Translation3d(tracking.motion * at - at)), true, tracking.support);
  }
};

}  // namespace

const char* MotionSourceName(MotionSource source) { return NameIn(kMotionSources, source); }

std::optional<MotionSource> MotionSourceFromName(std::string_view name) {
  if (name == "weak_tracking") return MotionSource::kWeakTracking;
  return ValueIn(kMotionSources, name);
}

std::vector<MotionSource> DefaultMotionStrategies() {
  return {MotionSource::kFoveal, MotionSource::kPeripheral, MotionSource::kChange, MotionSource::kWeakTracking};
}

std::vector<MotionSource> Without(std::vector<MotionSource> strategies, MotionSource source) {
  strategies.erase(std::remove(strategies.begin(), strategies.end(), source), strategies.end());
  return strategies;
}

bool Tries(const std::vector<MotionSource>& strategies, MotionSource source) {
  return std::find(strategies.begin(), strategies.end(), source) != strategies.end();
}

MoveEvidence::MoveEvidence(const CameraFrames& before, const CameraFrames& after, const FeatureCloud& foveal_before,
                           const std::vector<int>& foveal_hypothesis, const FeatureCloud& peripheral_before,
                           const std::vector<int>& peripheral_hypothesis, const Eigen::Vector3d& target,
                           const StereoGeometry& peripheral_geometry, CloudMaker cloud, std::vector<StageTime>& timings)
    : before(before),
      after(after),
      foveal_before(foveal_before),
      foveal_hypothesis(foveal_hypothesis),
      peripheral_before(peripheral_before),
      peripheral_hypothesis(peripheral_hypothesis),
      target(target),
      peripheral_geometry(peripheral_geometry),
      timings(timings),
      cloud_(std::move(cloud)) {}

const FeatureCloud& MoveEvidence::FovealAfter() {
  if (!foveal_after_) foveal_after_ = cloud_(true, "foveal cloud (same posture)");
  return *foveal_after_;
}

const FeatureCloud& MoveEvidence::PeripheralAfter() {
  if (!peripheral_after_) peripheral_after_ = cloud_(false, "peripheral cloud");
  return *peripheral_after_;
}

const ValidationReport& MoveEvidence::FovealTracking(const ValidationOptions& options) {
  if (!foveal_tracking_) {
    const FeatureCloud& after = FovealAfter();
    const auto t0 = SteadyClock::now();
    foveal_tracking_ = ValidateHypothesis(foveal_before, foveal_hypothesis, after, ValidationFilter::kRigidBodyMotion,
                                          Isometry3d::Identity(), options);
    timings.push_back({"foveal tracking", MsSince(t0), false});
  }
  return *foveal_tracking_;
}

std::unique_ptr<MotionStrategy> MakeMotionStrategy(MotionSource source) {
  switch (source) {
    case MotionSource::kFoveal:
      return std::make_unique<FovealTracking>();
    case MotionSource::kPeripheral:
      return std::make_unique<PeripheralTracking>();
    case MotionSource::kChange:
      return std::make_unique<ImageChange>();
    case MotionSource::kWeakTracking:
      return std::make_unique<WeakTracking>();
    case MotionSource::kNone:
      break;
  }
  throw std::invalid_argument("no motion strategy is called \"none\"");
}

MotionFinding FindMotion(const std::vector<MotionSource>& strategies, MoveEvidence& evidence,
                         const MotionFindingOptions& options) {
  MotionFinding out;
  for (MotionSource source : strategies) {
    MotionEstimate e = MakeMotionStrategy(source)->Find(evidence, options);
    if (e.Found()) {
      out.estimate = std::move(e);
      return out;
    }
    if (!e.reason.empty()) out.why_not += (out.why_not.empty() ? "" : "; ") + e.reason;
  }
  return out;
}

double PostureChange(const JointState& a, const JointState& b) {
  double change = 0;
  for (size_t j = 0; j < a.size() && j < b.size(); ++j) change = std::max(change, std::abs(a[j] - b[j]));
  return change;
}

bool SameShape(const cv::Mat& a, const cv::Mat& b) {
  return !a.empty() && a.size() == b.size() && a.type() == b.type();
}

std::optional<Eigen::Vector3d> MedianPoint(const FeatureCloud& cloud, const std::vector<int>& points) {
  if (points.empty()) return std::nullopt;
  Eigen::Vector3d median;
  std::vector<double> values(points.size());
  for (int axis = 0; axis < 3; ++axis) {
    for (size_t k = 0; k < points.size(); ++k) values[k] = cloud.world[static_cast<size_t>(points[k])][axis];
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    median[axis] = *mid;
  }
  return median;
}

std::optional<Eigen::Vector3d> PlaceChange(const ChangedRegion& region, const StereoGeometry& geometry,
                                           const std::optional<PlaneModel>& table, const FeatureCloud& cloud,
                                           const std::vector<int>& points, int min_points) {
  if (table) return RegionOnTable(region, geometry, *table);
  if (static_cast<int>(points.size()) < min_points) return std::nullopt;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : points) c += cloud.world[static_cast<size_t>(i)];
  return Eigen::Vector3d(c / static_cast<double>(points.size()));
}

}  // namespace saccade
