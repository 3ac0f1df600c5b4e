#include "engine/session/learning.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <future>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <unordered_map>

#include "engine/features/features.h"
#include "engine/geometry/stereo.h"
#include "engine/hypotheses/change.h"
#include "engine/recognition/image_views.h"

namespace saccade {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point since) { return std::chrono::duration<double, std::milli>(Clock::now() - since).count(); }

constexpr const char* kPrompt = "Please move the object I am looking at";
constexpr const char* kShowPrompt = "Please move the object you mean: I do not see it yet";

cv::Vec3b ColourAt(const cv::Mat& bgr, const cv::Point2f& p) {
  if (bgr.empty() || bgr.type() != CV_8UC3) return {};
  const int x = std::clamp(static_cast<int>(p.x + 0.5f), 0, bgr.cols - 1);
  const int y = std::clamp(static_cast<int>(p.y + 0.5f), 0, bgr.rows - 1);
  return bgr.at<cv::Vec3b>(y, x);
}

/// The object's features tracked in `cloud` (the view `bgr` is the left image of).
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

/// The appearance of `points` of `cloud` (an initial hypothesis).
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

/// The largest joint difference between two states (radians).
double PostureChange(const JointState& a, const JointState& b) {
  double change = 0;
  for (size_t j = 0; j < a.size() && j < b.size(); ++j) change = std::max(change, std::abs(a[j] - b[j]));
  return change;
}

bool SameShape(const cv::Mat& a, const cv::Mat& b) {
  return !a.empty() && a.size() == b.size() && a.type() == b.type();
}

/// The points of `cloud` whose left image position lies in `mask` (CV_8U, non-zero inside).
std::vector<int> PointsInMask(const FeatureCloud& cloud, const cv::Mat& mask) {
  std::vector<int> out;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const int u = static_cast<int>(std::lround(cloud.image[i].x)), v = static_cast<int>(std::lround(cloud.image[i].y));
    if (u >= 0 && v >= 0 && u < mask.cols && v < mask.rows && mask.at<uchar>(v, u)) out.push_back(static_cast<int>(i));
  }
  return out;
}

/// Where a changed region stands: on the table when there is one (RegionOnTable), else the
/// centroid of `points` of `cloud` when there are at least `min_points`.
std::optional<Eigen::Vector3d> PlaceChange(const ChangedRegion& region, const StereoGeometry& geometry,
                                           const std::optional<PlaneModel>& table, const FeatureCloud& cloud,
                                           const std::vector<int>& points, int min_points) {
  if (table) return RegionOnTable(region, geometry, *table);
  if (static_cast<int>(points.size()) < min_points) return std::nullopt;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : points) c += cloud.world[static_cast<size_t>(i)];
  return Eigen::Vector3d(c / static_cast<double>(points.size()));
}

std::vector<int> AllPoints(const FeatureCloud& cloud) {
  std::vector<int> out(cloud.size());
  std::iota(out.begin(), out.end(), 0);
  return out;
}

/// `points` of one cloud carried into another by `matches` (before -> after).
std::vector<int> Carry(const std::vector<int>& points, const std::vector<FeatureMatch>& matches) {
  std::unordered_map<int, int> to;
  for (const auto& m : matches) to.emplace(m.before, m.after);
  std::vector<int> out;
  for (int p : points) {
    if (const auto it = to.find(p); it != to.end()) out.push_back(it->second);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// Points of `cloud` within `radius` of any of `points` of `from` moved by `motion`.
std::vector<int> NearPoints(const FeatureCloud& cloud, const FeatureCloud& from, const std::vector<int>& points,
                            const Isometry3d& motion, double radius) {
  std::vector<Eigen::Vector3d> moved;
  moved.reserve(points.size());
  for (int p : points) moved.push_back(motion * from.world[static_cast<size_t>(p)]);
  std::vector<int> out;
  const double r2 = radius * radius;
  for (size_t i = 0; i < cloud.size(); ++i) {
    for (const auto& m : moved) {
      if ((cloud.world[i] - m).squaredNorm() <= r2) {
        out.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  return out;
}

std::vector<int> AfterPoints(const std::vector<FeatureMatch>& matches) {
  std::vector<int> out;
  for (const auto& m : matches) out.push_back(m.after);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<int> Union(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::sort(a.begin(), a.end());
  a.erase(std::unique(a.begin(), a.end()), a.end());
  return a;
}

/// The view of a cloud with the hypothesis marked, and (when given) the confirmed and candidate
/// features of a validation whose "after" side is this cloud.
ViewState MakeView(const FeatureCloud& cloud, const std::vector<int>& hypothesis,
                   const ValidationReport* report = nullptr) {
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

}  // namespace

const char* StepName(LearningStep step) {
  switch (step) {
    case LearningStep::kStart:
      return "start";
    case LearningStep::kHypotheses:
      return "hypotheses";
    case LearningStep::kReady:
      return "ready";
    case LearningStep::kTracked:
      return "tracked";
    case LearningStep::kDone:
      return "done";
    case LearningStep::kFailed:
      return "failed";
    case LearningStep::kPaused:
      return "paused";
  }
  return "?";
}

const char* RepresentationName(Representation r) {
  switch (r) {
    case Representation::kPeripheral:
      return "peripheral";
    case Representation::kFovealRbmf:
      return "foveal_rbmf";
    case Representation::kFovealSff:
      return "foveal_sff";
  }
  return "?";
}

std::optional<Representation> RepresentationFromName(std::string_view name) {
  for (Representation r : {Representation::kPeripheral, Representation::kFovealRbmf, Representation::kFovealSff})
    if (name == RepresentationName(r)) return r;
  return std::nullopt;
}

void LearningOptions::Check() const {
  perception.Check();
  validation.Check();
  accumulation.Check();
  if (pushes < 1) throw std::invalid_argument("learning: pushes must be >= 1");
  if (!foveal_rbmf && !foveal_sff) throw std::invalid_argument("learning: choose at least one foveal filter");
  if (!(transfer_radius > 0)) throw std::invalid_argument("learning: transfer_radius must be > 0");
  transfer.Check();
  if (min_tracked_features < 1) throw std::invalid_argument("learning: min_tracked_features must be >= 1");
  if (!(max_hint_distance > 0)) throw std::invalid_argument("learning: max_hint_distance must be > 0");
  hue.Check();
  if (recogniser) recogniser->options.Check();
  if (!(recognition_radius > 0)) throw std::invalid_argument("learning: recognition_radius must be > 0");
  if (recognition_min_points < 1) throw std::invalid_argument("learning: recognition_min_points must be >= 1");
  if (recognition_min_confirmed < 0) throw std::invalid_argument("learning: recognition_min_confirmed must be >= 0");
  if (!(recognition_fixation_radius > 0))
    throw std::invalid_argument("learning: recognition_fixation_radius must be > 0");
  if (!(recognition_fixation_height > 0))
    throw std::invalid_argument("learning: recognition_fixation_height must be > 0");
  change.Check();
  if (min_moved_points < 1) throw std::invalid_argument("learning: min_moved_points must be >= 1");
  if (!(max_posture_change >= 0)) throw std::invalid_argument("learning: max_posture_change must be >= 0");
  if (!(lost_change_margin >= 0)) throw std::invalid_argument("learning: lost_change_margin must be >= 0");
  segment.Check();
  if (segment_grid < 1 || !(segment_patch > 1) || segment_max_points < 1)
    throw std::invalid_argument("learning: need segment_grid >= 1, segment_patch > 1 and segment_max_points >= 1");
  if (!(segment_max_hue_distance >= 0 && segment_max_hue_distance <= 1))
    throw std::invalid_argument("learning: segment_max_hue_distance in [0, 1]");
  if (!(corrective_search_radius >= 0) || !(corrective_max_shift > 0))
    throw std::invalid_argument("learning: corrective_search_radius >= 0 and corrective_max_shift > 0");
}

double LearningSnapshot::ResultMs() const {
  double ms = 0;
  for (const auto& t : timings) ms += t.device || t.after_result ? 0 : t.ms;
  return ms;
}

LearningSession::LearningSession(const Head& head, HeadActuator& actuator, FrameSource& cameras, Teacher& teacher,
                                 LearningOptions options)
    : head_(head), actuator_(actuator), cameras_(cameras), teacher_(teacher), options_(std::move(options)) {
  options_.Check();
  for (auto& r : object_.representations) r = AccumulatedObject(options_.accumulation);
  LearningSnapshot s;
  s.pushes = options_.pushes;
  s.message = "ready to look for object hypotheses";
  Publish(std::move(s));
}

std::shared_ptr<const LearningSnapshot> LearningSession::Snapshot() const {
  std::lock_guard lock(mutex_);
  return snapshot_;
}

void LearningSession::Publish(LearningSnapshot s) {
  s.step = step_;
  s.moves = moves_;
  s.validated_moves = validated_moves_;
  s.pushes = options_.pushes;
  s.hypotheses = hypotheses_;
  s.chosen = chosen_;
  s.target = target_;
  s.motion_source = motion_source_;
  for (int r = 0; r < kNumRepresentations; ++r)
    s.accumulated[static_cast<size_t>(r)] = static_cast<int>(object_.representations[static_cast<size_t>(r)].size());
  s.object = std::make_shared<const LearnedObject>(object_);
  auto shared = std::make_shared<const LearningSnapshot>(std::move(s));
  std::lock_guard lock(mutex_);
  snapshot_ = std::move(shared);
}

void LearningSession::Fail(LearningSnapshot& s, const std::string& error) {
  step_ = LearningStep::kFailed;
  s.error = error;
  s.message = "stopped: " + error;
}

void LearningSession::Pause(LearningSnapshot& s, LearningStep in, const std::string& error) {
  step_ = LearningStep::kPaused;
  paused_in_ = in;
  s.error = error;
  s.paused_in = in;
  s.message =
      "paused: " + error + "; everything learned so far is kept, and the session goes on when the device is back";
}

LookReport LearningSession::Look(const Eigen::Vector3d& target, LearningSnapshot& s) {
  const auto t0 = Clock::now();
  LookReport look = LookAt(head_, actuator_, cameras_, target, options_.look);
  const double wall = Ms(t0);
  s.timings.push_back({"gaze", look.gaze.ms, false});
  // The wall time of the move and the grab: the head's motion on a real head, the render on the
  // simulated one (whose reported duration is what a real head would take, not time spent here).
  s.timings.push_back({"saccade and grab", std::max(0.0, wall - look.gaze.ms), true});
  return look;
}

bool LearningSession::GrabInto(CameraFrames* frames, const char* stage, LearningSnapshot& s) {
  const auto t0 = Clock::now();
  const LearningStep in = step_;
  FrameResult r = cameras_.Grab();
  s.timings.push_back({stage, Ms(t0), true});
  if (!r.ok) {
    const std::string why = std::string("the cameras gave no frames (") + stage + "): " + r.error;
    if (r.fault)
      Pause(s, in, why);
    else
      Fail(s, why);
    return false;
  }
  *frames = std::move(r.frames);
  return true;
}

FeatureCloud LearningSession::Cloud(const CameraFrames& frames, bool foveal, const char* stage,
                                    LearningSnapshot& s) const {
  const auto t0 = Clock::now();
  const CameraId l = foveal ? CameraId::kFovealLeft : CameraId::kPeripheralLeft;
  const CameraId r = foveal ? CameraId::kFovealRight : CameraId::kPeripheralRight;
  const StereoCloud cloud =
      ComputeStereoCloud(frames.images[static_cast<size_t>(Index(l))], frames.images[static_cast<size_t>(Index(r))],
                         HeadStereo(head_, frames.joints, foveal), options_.perception);
  FeatureCloud out = FeatureCloud::FromStereo(cloud);
  s.timings.push_back({stage, Ms(t0), false});
  return out;
}

ValidationOptions LearningSession::PeripheralValidation() const {
  ValidationOptions v = options_.validation;
  v.candidates_per_feature = options_.peripheral_candidates;
  return v;
}

bool LearningSession::Choose(int hypothesis_id) {
  if (step_ != LearningStep::kHypotheses) return false;
  for (const auto& h : hypotheses_) {
    if (h.id != hypothesis_id) continue;
    chosen_ = hypothesis_id;
    target_ = h.centroid;
    LearningSnapshot s = *Snapshot();
    s.message = "hypothesis " + std::to_string(h.id) + " chosen (" + std::to_string(h.points.size()) + " points)";
    s.peripheral = MakeView(start_peripheral_, h.points);
    Publish(std::move(s));
    return true;
  }
  return false;
}

bool LearningSession::FindByMotion() {
  if (step_ != LearningStep::kHypotheses) return false;
  LearningSnapshot s;
  bool found = false;
  try {
    found = StepFindByMotion(s);
  } catch (const std::exception& e) {  // a broken contract: report it, keep the data
    Fail(s, e.what());
  }
  if (s.frames.images[0].empty()) s.frames = frames_;
  Publish(std::move(s));
  return found;
}

bool LearningSession::StepFindByMotion(LearningSnapshot& s) {
  auto t0 = Clock::now();
  const TeacherReply reply = teacher_.Move({0, target_, kShowPrompt});
  s.timings.push_back({"teacher", Ms(t0), true});
  if (!reply.ok) {
    Fail(s, "the teacher could not move the object: " + reply.error);
    return false;
  }
  const cv::Mat before_left = frames_.images[Index(CameraId::kPeripheralLeft)].clone();
  const JointState before_joints = frames_.joints;
  if (!GrabInto(&frames_, "grab", s)) {
    paused_in_find_ = step_ == LearningStep::kPaused;
    return false;
  }
  s.frames = frames_;
  const double posture_change = PostureChange(before_joints, frames_.joints);
  if (!SameShape(before_left, frames_.images[Index(CameraId::kPeripheralLeft)]) ||
      posture_change > options_.max_posture_change) {
    Fail(s, "the view before the teacher's move cannot be compared with the view after it (the head moved by up to " +
                std::to_string(posture_change) + " rad, or the images differ in size)");
    return false;
  }
  t0 = Clock::now();
  const auto& images = frames_.images;
  const StereoGeometry peripheral = HeadStereo(head_, frames_.joints, false);
  PeripheralPerception p =
      PerceivePeripheral(images[Index(CameraId::kPeripheralLeft)], images[Index(CameraId::kPeripheralRight)],
                         peripheral, options_.perception);
  FeatureCloud after = FeatureCloud::FromStereo(p.cloud);
  // What changed in the left image (the head has not moved): the region the object left and
  // the one it went to. The hypothesis: the points there above the table; it stands where the
  // region meets the table.
  const ChangedRegion region = LargestChange(before_left, images[Index(CameraId::kPeripheralLeft)], options_.change);
  std::vector<char> table(after.size(), 0);
  for (int i : p.hypotheses.table.points) table[static_cast<size_t>(i)] = 1;
  const Eigen::Vector3d up = options_.perception.hypotheses.up.normalized();
  const double floor = p.hypotheses.table.plane.offset + options_.perception.hypotheses.table_threshold;
  std::vector<int> best;
  for (int i : PointsInMask(after, region.mask)) {
    if (!table[static_cast<size_t>(i)] &&
        !(p.hypotheses.table.found && up.dot(after.world[static_cast<size_t>(i)]) < floor))
      best.push_back(i);
  }
  table_.reset();
  if (p.hypotheses.table.found) table_ = p.hypotheses.table.plane;
  const std::optional<Eigen::Vector3d> where =
      PlaceChange(region, peripheral, table_, after, best, options_.min_moved_points);
  s.timings.push_back({"peripheral hypotheses and changes", Ms(t0), false});
  start_peripheral_ = std::move(after);
  hypotheses_ = std::move(p.hypotheses.hypotheses);
  if (!where) {
    // The scene is the new one now; the hypotheses are those formed in it.
    if (hypotheses_.empty()) {
      Fail(s, "nothing that moved was seen, and the new view has no object hypotheses");
      return false;
    }
    chosen_ = hypotheses_.front().id;
    target_ = hypotheses_.front().centroid;
    s.message = !region.found ? "nothing that moved was seen (" + std::to_string(region.changed_pixels) +
                                    " changed pixels, no region of " + std::to_string(options_.change.min_area) + ")"
                              : "what moved could not be placed (no table seen, and " + std::to_string(best.size()) +
                                    " points where the image changed)";
    s.peripheral = MakeView(start_peripheral_, {});
    return false;
  }
  std::sort(best.begin(), best.end());
  Hypothesis moved;
  moved.id = static_cast<int>(hypotheses_.size());
  moved.kind = SurfaceKind::kCluster;
  moved.points = best;
  moved.centroid = *where;
  hypotheses_.push_back(moved);
  chosen_ = moved.id;
  target_ = moved.centroid;
  s.peripheral = MakeView(start_peripheral_, moved.points);
  char text[200];
  std::snprintf(text, sizeof(text),
                "the teacher moved it: hypothesis %d (%d changed pixels, %zu points there) at "
                "(%.2f, %.2f, %.2f) chosen",
                moved.id, region.area, moved.points.size(), where->x(), where->y(), where->z());
  s.message = text;
  return true;
}

std::shared_ptr<const LearningSnapshot> LearningSession::Step() {
  if (step_ == LearningStep::kDone || step_ == LearningStep::kFailed) return Snapshot();
  LearningSnapshot s;
  if (step_ == LearningStep::kPaused && paused_in_find_) {
    // FindByMotion was interrupted: once the cameras give frames again, back to the hypotheses
    // (the teacher shows the object again with another FindByMotion).
    step_ = LearningStep::kHypotheses;
    if (GrabInto(&frames_, "grab", s)) {
      paused_in_find_ = false;
      s.message = "the cameras are back: move the object again to show it";
    }
    if (s.frames.images[0].empty()) s.frames = frames_;
    Publish(std::move(s));
    return Snapshot();
  }
  if (step_ == LearningStep::kPaused) step_ = paused_in_;  // try the interrupted step again
  try {
    switch (step_) {
      case LearningStep::kStart:
        StepStart(s);
        break;
      case LearningStep::kHypotheses:
        StepLook(s);
        break;
      case LearningStep::kReady:
        StepMove(s);
        break;
      case LearningStep::kTracked:
        StepValidate(s);
        break;
      default:
        break;
    }
  } catch (const std::exception& e) {  // a broken contract in a step: report it, keep the data
    Fail(s, e.what());
  }
  if (s.frames.images[0].empty()) s.frames = frames_;
  Publish(std::move(s));
  return Snapshot();
}

std::shared_ptr<const LearningSnapshot> LearningSession::Run() {
  if (step_ == LearningStep::kPaused) Step();  // try the interrupted step again
  while (step_ != LearningStep::kDone && step_ != LearningStep::kFailed && step_ != LearningStep::kPaused) Step();
  return Snapshot();
}

void LearningSession::StepStart(LearningSnapshot& s) {
  if (!GrabInto(&frames_, "grab", s)) return;
  const auto t0 = Clock::now();
  const auto& images = frames_.images;
  const PeripheralPerception p =
      PerceivePeripheral(images[Index(CameraId::kPeripheralLeft)], images[Index(CameraId::kPeripheralRight)],
                         HeadStereo(head_, frames_.joints, false), options_.perception);
  start_peripheral_ = FeatureCloud::FromStereo(p.cloud);
  hypotheses_ = p.hypotheses.hypotheses;
  table_.reset();
  if (p.hypotheses.table.found) table_ = p.hypotheses.table.plane;
  s.timings.push_back({"peripheral hypotheses", Ms(t0), false});
  if (hypotheses_.empty()) {
    Fail(s, "no object hypotheses in the peripheral view");
    return;
  }
  const Hypothesis* chosen = &hypotheses_.front();  // the largest
  if (options_.chosen_hypothesis >= 0) {
    chosen = nullptr;
    for (const auto& h : hypotheses_) chosen = h.id == options_.chosen_hypothesis ? &h : chosen;
    if (!chosen) {
      Fail(s, "there is no peripheral hypothesis " + std::to_string(options_.chosen_hypothesis) + " (there are " +
                  std::to_string(hypotheses_.size()) + ")");
      return;
    }
  } else if (options_.use_target_hint) {
    // The hypothesis with the point nearest the hint (a point on or inside the object shown).
    auto distance = [&](const Hypothesis& h) {
      double best = std::numeric_limits<double>::max();
      for (int i : h.points)
        best = std::min(best, (start_peripheral_.world[static_cast<size_t>(i)] - options_.target_hint).norm());
      return best;
    };
    for (const auto& h : hypotheses_) {
      if (distance(h) < distance(*chosen)) chosen = &h;
    }
    const double d = distance(*chosen);
    if (d > options_.max_hint_distance) {
      char text[200];
      std::snprintf(text, sizeof(text),
                    "no hypothesis within %.0f cm of the point shown (%.3f, %.3f, %.3f): the nearest, %d, has its "
                    "nearest point %.0f cm away",
                    100 * options_.max_hint_distance, options_.target_hint.x(), options_.target_hint.y(),
                    options_.target_hint.z(), chosen->id, 100 * d);
      Fail(s, text);
      return;
    }
  }
  chosen_ = chosen->id;
  target_ = chosen->centroid;
  step_ = LearningStep::kHypotheses;
  s.peripheral = MakeView(start_peripheral_, chosen->points);
  s.message = std::to_string(hypotheses_.size()) + " hypotheses; chosen: " + std::to_string(chosen_) + " (" +
              std::to_string(chosen->points.size()) + " points)";
}

std::vector<int> PointsAtFixation(const FeatureCloud& cloud, const Eigen::Vector3d& at,
                                  const std::optional<PlaneModel>& table, double table_threshold, double radius,
                                  double height) {
  std::vector<int> near;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& x = cloud.world[i];
    if (table) {
      const Eigen::Vector3d& up = table->normal;
      const double above = up.dot(x) - table->offset;
      if (above < table_threshold || above > height) continue;
      const Eigen::Vector3d d = x - at;
      if ((d - up.dot(d) * up).norm() > radius) continue;
    } else if ((x - at).norm() > radius) {
      continue;
    }
    near.push_back(static_cast<int>(i));
  }
  return near;
}

std::vector<int> LearningSession::FixationPoints(const FeatureCloud& cloud, const Eigen::Vector3d& at) const {
  return PointsAtFixation(cloud, at, table_, options_.perception.hypotheses.table_threshold,
                          options_.recognition_fixation_radius, options_.recognition_fixation_height);
}

std::optional<LearnedView> LearningSession::SegmentView(const CameraFrames& frames, const Eigen::Vector3d& at,
                                                        const Isometry3d& object_from_world,
                                                        LearningSnapshot& s) const {
  if (!options_.segment_plain) return std::nullopt;
  if (!table_) {
    s.segment_reason = "no table seen: the plain object is not segmented";
    return std::nullopt;
  }
  const cv::Mat& left = frames.images[static_cast<size_t>(Index(CameraId::kFovealLeft))];
  const cv::Mat& right = frames.images[static_cast<size_t>(Index(CameraId::kFovealRight))];
  if (left.empty() || right.empty() || left.type() != CV_8UC3 || right.type() != CV_8UC3) {
    s.segment_reason = "the foveal images are not colour images";
    return std::nullopt;
  }
  const auto t0 = Clock::now();
  const StereoGeometry g = HeadStereo(head_, frames.joints, true);
  const ParallaxSegment segment = SegmentAbovePlane(left, right, g, *table_, at, options_.segment);
  std::optional<LearnedView> out;
  if (!segment.found) {
    s.segment_reason = segment.reason;
  } else {
    s.segment_reason.clear();
    {
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(segment.mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
        return cv::contourArea(a) < cv::contourArea(b);
      });
      s.segment_outline.clear();
      if (largest != contours.end()) {
        std::vector<cv::Point> simple;
        cv::approxPolyDP(*largest, simple, 1.5, true);
        for (const cv::Point& p : simple)
          s.segment_outline.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
      }
    }
    // A large segment gets a sparser grid: at most about `segment_max_points` points.
    const int step = std::max(
        options_.segment_grid,
        static_cast<int>(std::ceil(std::sqrt(static_cast<double>(segment.area) / options_.segment_max_points))));
    const FeatureSet grid = DescribeGrid(left, segment.mask, step, options_.segment_patch);
    LearnedView v;
    v.step = moves_;
    v.segment = true;
    v.descriptors = grid.descriptors;
    // Where a grid point is in the object's frame: on the upright plane through the fixation
    // that faces the camera (the segment has no depth of its own).
    for (const cv::KeyPoint& k : grid.keypoints) {
      const Eigen::Vector3d x = OnUprightPlane(g, table_->normal, at, k.pt).value_or(at);
      v.feature_ids.push_back(-1);
      v.image.push_back(k.pt);
      v.in_object.push_back((object_from_world * x).cast<float>());
      v.colour.push_back(ColourAt(left, k.pt));
    }
    v.hue = HueHistogram(left, segment.mask, options_.hue);
    if (v.image.size() >= 3) v.thumbnail = Thumbnail(left, v.image, options_.hue.ellipse_sigmas);
    out = std::move(v);
  }
  s.timings.push_back({"foveal segment", Ms(t0), false});
  return out;
}

std::optional<Eigen::Vector3d> LearningSession::CorrectiveTarget(const CameraFrames& frames, const Eigen::Vector3d& at,
                                                                 LearningSnapshot& s) const {
  if (!options_.segment_plain || !table_ || options_.corrective_search_radius <= options_.segment.search_radius)
    return std::nullopt;
  const cv::Mat& left = frames.images[static_cast<size_t>(Index(CameraId::kFovealLeft))];
  const cv::Mat& right = frames.images[static_cast<size_t>(Index(CameraId::kFovealRight))];
  if (left.empty() || right.empty() || left.type() != CV_8UC3 || right.type() != CV_8UC3) return std::nullopt;
  const auto t0 = Clock::now();
  ParallaxOptions wide = options_.segment;
  wide.search_radius = options_.corrective_search_radius;
  const StereoGeometry g = HeadStereo(head_, frames.joints, true);
  const ParallaxSegment segment = SegmentAbovePlane(left, right, g, *table_, at, wide);
  s.timings.push_back({"corrective segment", Ms(t0), false});
  const std::optional<Eigen::Vector3d> x = SegmentCentre(segment, g, table_->normal, at);
  if (!x) return std::nullopt;
  if ((*x - at).norm() > options_.corrective_max_shift) return std::nullopt;
  return x;
}

void LearningSession::StepLook(LearningSnapshot& s) {
  const Hypothesis* chosen = nullptr;
  for (const auto& h : hypotheses_) chosen = h.id == chosen_ ? &h : chosen;
  if (!chosen) throw std::logic_error("learning: the chosen hypothesis is gone");
  // The saccade, and the views there.
  auto look_at = [&](const Eigen::Vector3d& at) {
    const LookReport look = Look(at, s);
    if (!look.ok) {
      const std::string why = "could not look at hypothesis " + std::to_string(chosen_) + ": " + look.error;
      if (look.device_fault)
        Pause(s, LearningStep::kHypotheses, why);
      else
        Fail(s, why);
      return false;
    }
    frames_ = look.frames.frames;
    foveal_before_ = Cloud(frames_, true, "foveal cloud", s);
    foveal_hypothesis_ = AllPoints(foveal_before_);
    peripheral_before_ = Cloud(frames_, false, "peripheral cloud", s);
    const auto t0 = Clock::now();
    peripheral_hypothesis_ = NearPoints(peripheral_before_, start_peripheral_, chosen->points, Isometry3d::Identity(),
                                        options_.transfer_radius);
    s.timings.push_back({"hypothesis transfer", Ms(t0), false});
    world_from_fovea_before_ = head_.WorldFromCamera(CameraId::kFovealLeft, frames_.joints);
    return true;
  };
  if (!look_at(target_)) return;
  std::optional<LearnedView> plain;  // the plain object's segment, when its points are few
  std::string correction;
  for (bool corrected = false;;) {
    // The initial hypothesis in the foveal view, the one recognised.
    if (!options_.recognise_near_hypothesis) {
      s.recognised = foveal_hypothesis_;
      break;
    }
    std::vector<int> near = NearPoints(foveal_before_, peripheral_before_, peripheral_hypothesis_,
                                       Isometry3d::Identity(), options_.recognition_radius);
    segment_hue_.clear();
    if (static_cast<int>(near.size()) < options_.min_tracked_features) {
      // Too few points near the peripheral hypothesis (a plain or small object, or one found by
      // what changed): the object segmented where the head looks; else the points around where
      // the head looks, where the object is, that are not on the table; the whole view (other
      // objects too) only when that is too few as well.
      near = FixationPoints(foveal_before_, target_);
      plain = SegmentView(frames_, target_, object_.world_from_object.inverse(), s);
      if (!plain && !corrected) {
        // The head looks beside the object: a corrective saccade to the segment nearest.
        if (const auto at = CorrectiveTarget(frames_, target_, s)) {
          char text[160];
          std::snprintf(text, sizeof(text), "a corrective saccade of %.1f cm to the object beside the fixation. ",
                        100 * (*at - target_).norm());
          correction = text;
          target_ = *at;
          corrected = true;
          if (!look_at(target_)) return;
          continue;
        }
      }
      if (plain) segment_hue_ = plain->hue;  // what the moves' segments are compared with
      if (plain && (plain->descriptors.rows < options_.recognition_min_points ||
                    static_cast<int>(near.size()) >= options_.min_tracked_features))
        plain.reset();
      if (static_cast<int>(near.size()) < options_.recognition_min_points) near = foveal_hypothesis_;
    }
    s.recognised = std::move(near);
    break;
  }
  if (options_.recogniser) {
    const auto t1 = Clock::now();
    const Recogniser& rec = *options_.recogniser;
    const std::vector<int>& near = s.recognised;
    const Appearance foveal =
        plain ? Describe(rec.vocabulary, plain->descriptors, plain->hue)
              : DescribePoints(rec, foveal_before_, near,
                               frames_.images[static_cast<size_t>(Index(CameraId::kFovealLeft))], options_.hue);
    const Appearance peripheral =
        DescribePoints(rec, peripheral_before_, peripheral_hypothesis_,
                       frames_.images[static_cast<size_t>(Index(CameraId::kPeripheralLeft))], options_.hue);
    for (Representation r : {Representation::kFovealRbmf, Representation::kFovealSff})
      s.recognition[static_cast<size_t>(r)] = rec.Recognise(RepresentationName(r), foveal);
    s.recognition[static_cast<size_t>(Representation::kPeripheral)] =
        rec.Recognise(RepresentationName(Representation::kPeripheral), peripheral);
    s.timings.push_back({"recognition", Ms(t1), false});
  }
  step_ = LearningStep::kReady;
  s.peripheral = MakeView(peripheral_before_, peripheral_hypothesis_);
  s.foveal = MakeView(foveal_before_, foveal_hypothesis_);
  s.message = correction + kPrompt;
}

void LearningSession::StepMove(LearningSnapshot& s) {
  auto t0 = Clock::now();
  if (!teacher_moved_) {  // (made already when the grab after it failed and the session resumes)
    ++moves_;
    const TeacherReply reply = teacher_.Move({moves_, target_, kPrompt});
    s.timings.push_back({"teacher", Ms(t0), true});
    if (!reply.ok) {
      --moves_;
      Fail(s, "the teacher could not move the object: " + reply.error);
      return;
    }
    teacher_moved_ = true;
  }
  // The view before the move (same posture), to see where the object went if it is not tracked.
  const cv::Mat before_left = frames_.images[static_cast<size_t>(Index(CameraId::kPeripheralLeft))];
  const JointState before_joints = frames_.joints;
  if (!GrabInto(&frames_, "grab", s)) return;
  teacher_moved_ = false;
  moved_frames_ = frames_;
  peripheral_after_computed_ = false;
  const ValidationOptions& v = options_.validation;
  // The object's motion: in the foveal view while the object is still in it (its features are
  // many and precise there), else in the peripheral view (the paper's tracking, section V-A).
  const FeatureCloud foveal_same = Cloud(frames_, true, "foveal cloud (same posture)", s);
  t0 = Clock::now();
  const ValidationReport tracking = ValidateHypothesis(foveal_before_, foveal_hypothesis_, foveal_same,
                                                       ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), v);
  s.timings.push_back({"foveal tracking", Ms(t0), false});
  s.tracking = tracking_report_ = tracking;
  peripheral_report_.reset();
  motion_source_.clear();
  if (tracking.validated) {
    motion_ = tracking.motion;
    motion_source_ = "foveal";
  } else {
    peripheral_after_ = Cloud(frames_, false, "peripheral cloud", s);
    peripheral_after_computed_ = true;
    t0 = Clock::now();
    peripheral_report_ =
        ValidateHypothesis(peripheral_before_, peripheral_hypothesis_, peripheral_after_,
                           ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), PeripheralValidation());
    s.timings.push_back({"peripheral validation", Ms(t0), false});
    s.peripheral_validation = peripheral_report_;
    if (peripheral_report_->validated) {
      motion_ = peripheral_report_->motion;
      motion_source_ = "peripheral";
    }
  }
  std::string lost;  // why the object was not found by what changed either
  if (motion_source_.empty() && options_.find_lost_by_change) {
    t0 = Clock::now();
    const std::optional<Eigen::Vector3d> went = WhereItWent(before_left, before_joints, &lost);
    s.timings.push_back({"change", Ms(t0), false});
    if (went) {
      // Only where it went: the foveal validation after the saccade finds the motion.
      motion_ = Isometry3d(Eigen::Translation3d(*went - target_));
      motion_source_ = "change";
    }
  }
  if (motion_source_.empty() && options_.guess_from_weak_tracking && WeakTracking(tracking)) {
    // The foveal tracking found a motion that too few features follow to validate it (a small
    // object's few features): only where it puts the object is used; the foveal validation after
    // the saccade finds the motion, as after a change.
    motion_ = Isometry3d(Eigen::Translation3d(tracking.motion * target_ - target_));
    motion_source_ = "weak tracking";
  }
  if (motion_source_.empty()) {
    // Nothing moved, or the object was lost: not validated; the clouds before the move stay the
    // reference for the next one.
    object_.validated.push_back(false);
    step_ = moves_ >= options_.pushes ? LearningStep::kDone : LearningStep::kReady;
    s.message = "move " + std::to_string(moves_) +
                " not validated: the object's motion was not found (foveal: " + tracking.reason +
                "; peripheral: " + peripheral_report_->reason + (lost.empty() ? "" : "; " + lost) + ")";
    s.peripheral = MakeView(peripheral_before_, peripheral_hypothesis_);
    s.foveal = MakeView(foveal_before_, foveal_hypothesis_);
    if (options_.recogniser && options_.recognise_unconfirmed) {
      // The object was not followed: what the head still looks at, where it stood, is recognised
      // as the initial hypothesis was.
      const std::vector<int> near = FixationPoints(foveal_same, target_);
      std::optional<LearnedView> plain;
      if (static_cast<int>(near.size()) < options_.min_tracked_features) {
        plain = SegmentView(frames_, target_, object_.world_from_object.inverse(), s);
        if (plain && plain->descriptors.rows < options_.recognition_min_points) plain.reset();
      }
      if (plain || static_cast<int>(near.size()) >= options_.recognition_min_points) {
        const Recogniser& rec = *options_.recogniser;
        const Appearance a =
            plain ? Describe(rec.vocabulary, plain->descriptors, plain->hue)
                  : DescribePoints(rec, foveal_same, near,
                                   frames_.images[static_cast<size_t>(Index(CameraId::kFovealLeft))], options_.hue);
        for (Representation r : {Representation::kFovealRbmf, Representation::kFovealSff}) {
          s.recognition[static_cast<size_t>(r)] = rec.Recognise(RepresentationName(r), a);
          s.recognition_unconfirmed[static_cast<size_t>(r)] = true;
        }
      }
    }
    return;
  }
  step_ = LearningStep::kTracked;
  s.foveal = MakeView(foveal_same, {}, &tracking);
  if (peripheral_after_computed_) s.peripheral = MakeView(peripheral_after_, {}, &*peripheral_report_);
  char text[200];
  if (motion_source_ == "change")
    std::snprintf(text, sizeof(text),
                  "move %d: the object was not tracked; the image changed %.1f cm from where it stood; looking there",
                  moves_, 100 * (motion_ * target_ - target_).norm());
  else if (motion_source_ == "weak tracking")
    std::snprintf(text, sizeof(text),
                  "move %d: %d features followed the object %.1f cm, too few to validate it; looking there", moves_,
                  tracking.support, 100 * (motion_ * target_ - target_).norm());
  else
    std::snprintf(text, sizeof(text), "move %d: the object moved %.1f cm (found in the %s view); looking at it again",
                  moves_, 100 * (motion_ * target_ - target_).norm(), motion_source_.c_str());
  s.message = text;
}

bool LearningSession::WeakTracking(const ValidationReport& tracking) const {
  const ValidationOptions& v = options_.validation;
  if (tracking.validated || tracking.support < v.min_hypothesis_support) return false;
  const double shift = (tracking.motion * target_ - target_).norm();
  return shift >= v.rigid.min_motion && shift <= v.max_motion;
}

std::optional<Eigen::Vector3d> LearningSession::WhereItWent(const cv::Mat& before_left, const JointState& before_joints,
                                                            std::string* why) const {
  const cv::Mat& after_left = frames_.images[static_cast<size_t>(Index(CameraId::kPeripheralLeft))];
  if (!SameShape(before_left, after_left) ||
      PostureChange(before_joints, frames_.joints) > options_.max_posture_change) {
    *why = "the views before and after the move cannot be compared";
    return std::nullopt;
  }
  const std::vector<ChangedRegion> regions = ChangedRegions(before_left, after_left, options_.change);
  if (!regions.front().found) {
    *why = "nothing changed in the image (" + std::to_string(regions.front().changed_pixels) + " changed pixels)";
    return std::nullopt;
  }
  const StereoGeometry peripheral = HeadStereo(head_, frames_.joints, false);
  auto place = [&](const ChangedRegion& region) -> std::optional<Eigen::Vector3d> {
    if (!table_ && !peripheral_after_computed_) return std::nullopt;
    return PlaceChange(region, peripheral, table_, peripheral_after_,
                       table_ ? std::vector<int>{} : PointsInMask(peripheral_after_, region.mask),
                       options_.min_moved_points);
  };
  // Where the object stood, in the image: a region that reaches it holds the place it left (and,
  // after a short move, the place it went to as well); a region away from it, within the largest
  // motion validation accepts, is where it went after a long one.
  const auto stood = peripheral.left.Project(peripheral.world_from_left.inverse() * target_);
  const double m = options_.lost_change_margin;
  auto reaches = [&](const ChangedRegion& r) {
    return stood && stood->x() >= r.box.x - m && stood->y() >= r.box.y - m && stood->x() <= r.box.x + r.box.width + m &&
           stood->y() <= r.box.y + r.box.height + m;
  };
  std::optional<Eigen::Vector3d> left_from, went_to;
  for (const ChangedRegion& r : regions) {  // largest first
    const std::optional<Eigen::Vector3d> at = place(r);
    if (!at || (*at - target_).norm() > options_.validation.max_motion) continue;
    if (reaches(r)) {
      if (!left_from) left_from = at;
    } else if (!went_to) {
      went_to = at;
    }
  }
  if (!left_from && !went_to) {
    *why = "no change in the image near where the object stood could be placed";
    return std::nullopt;
  }
  // A change away from the object's place only counts when the object's place changed too.
  std::optional<Eigen::Vector3d> where = left_from && went_to ? went_to : left_from;
  if (!where) *why = "the image changed away from where the object stood, not where it stood";
  return where;
}

void LearningSession::StepValidate(LearningSnapshot& s) {
  const Eigen::Vector3d target = motion_ * target_;
  const LookReport look = Look(target, s);
  if (!look.ok) {
    const std::string why = "could not look at the moved object: " + look.error;
    if (look.device_fault)
      Pause(s, LearningStep::kTracked, why);
    else
      Fail(s, why);
    return;
  }
  frames_ = look.frames.frames;
  const FeatureCloud foveal_after = Cloud(frames_, true, "foveal cloud", s);
  const Isometry3d world_from_fovea = head_.WorldFromCamera(CameraId::kFovealLeft, frames_.joints);
  const Isometry3d after_from_before = world_from_fovea.inverse() * world_from_fovea_before_;
  const ValidationOptions& v = options_.validation;
  Isometry3d motion = motion_;
  // After a move that was not tracked, motion_ only says where the object went (see StepMove):
  // unless the foveal RBMF finds the motion, nothing is carried by it.
  bool guessed = motion_source_ == "change" || motion_source_ == "weak tracking";
  std::optional<ValidationReport> rbmf, sff;
  // Both filters match all the features before the move to those after it: once.
  auto t1 = Clock::now();
  const std::vector<FeatureMatch> matches =
      MatchFeatures(foveal_before_.descriptors, foveal_after.descriptors, {}, v.matching);
  s.timings.push_back({"foveal matching", Ms(t1), false});
  if (options_.foveal_rbmf) {
    const auto t0 = Clock::now();
    rbmf = ValidateHypothesis(foveal_before_, foveal_hypothesis_, foveal_after, ValidationFilter::kRigidBodyMotion,
                              after_from_before, v, &matches);
    if (rbmf->validated) {
      motion = rbmf->motion;
      guessed = false;
    }
    s.timings.push_back({"foveal RBMF", Ms(t0), false});
  }
  if (options_.foveal_sff) {
    const auto t0 = Clock::now();
    sff = ValidateHypothesis(foveal_before_, AllPoints(foveal_before_), foveal_after, ValidationFilter::kStaticFeature,
                             after_from_before, v, &matches);
    s.timings.push_back({"foveal SFF", Ms(t0), false});
  }
  auto t0 = Clock::now();
  const Isometry3d object_from_world_before = object_.world_from_object.inverse();
  object_.world_from_object = motion * object_.world_from_object;
  const Isometry3d object_from_world_after = object_.world_from_object.inverse();
  // A filter that did not validate loses nothing: its tracked features are carried over by the
  // object's motion.
  std::optional<std::vector<FeatureMatch>> carried;
  auto Carried = [&]() -> const std::vector<FeatureMatch>& {
    if (!carried)
      carried = guessed ? std::vector<FeatureMatch>{} : MatchGuided(foveal_before_, {}, foveal_after, motion, v.guided);
    return *carried;
  };
  const cv::Mat& foveal_image = frames_.images[static_cast<size_t>(Index(CameraId::kFovealLeft))];
  // A plain object (few features in the view): its segment where the head looks, made once.
  std::optional<std::optional<LearnedView>> plain;
  auto Plain = [&]() -> const std::optional<LearnedView>& {
    if (!plain) {
      plain = SegmentView(frames_, target, object_from_world_after, s);
      if (*plain && (*plain)->descriptors.rows < options_.recognition_min_points) plain->reset();
    }
    return *plain;
  };
  double hue_change = -1;  // the segment's hue histogram against the one before the move
  bool segment_learned = false;
  for (const auto& [report, r] : {std::pair{&rbmf, Representation::kFovealRbmf}, {&sff, Representation::kFovealSff}}) {
    if (!*report) continue;
    AccumulatedObject& rep = object_.representations[static_cast<size_t>(r)];
    if ((*report)->validated) {
      rep.Add(foveal_before_, foveal_after, (*report)->confirmed, object_from_world_before, object_from_world_after,
              moves_);
    } else {
      rep.Reindex(Carried());
    }
    LearnedView view = MakeLearnedView(rep, foveal_after, foveal_image, object_from_world_after, moves_, options_.hue);
    // A plain object (too few of its features in the view, the move not validated): its segment
    // is the view, learned when it shows the object seen before the move (its hue).
    const bool few = view.descriptors.rows < options_.min_tracked_features;
    if (few && !(*report)->validated && Plain()) {
      const LearnedView& seg = *Plain();
      if (!segment_hue_.empty() && segment_hue_.size() == seg.hue.size()) hue_change = ChiSquare(segment_hue_, seg.hue);
      if (hue_change >= 0 && hue_change <= options_.segment_max_hue_distance) {
        object_.views[static_cast<size_t>(r)].push_back(seg);
        segment_learned = true;
      }
    }
    if (options_.recogniser) {
      const Recogniser& rec = *options_.recogniser;
      const int confirmed = view.descriptors.rows;
      bool unconfirmed = false;  // answered by what the head looks at
      if (confirmed < std::max(options_.recognition_min_points, options_.recognition_min_confirmed) &&
          options_.recognise_unconfirmed) {
        // Little or nothing of the object is confirmed yet (its moves were not validated, or
        // confirmed a few features): what the head looks at, where the object went, is recognised
        // as the initial hypothesis was: its points there, or the plain object's segment when they
        // are few; the confirmed features when neither is there.
        const std::vector<int> near = FixationPoints(foveal_after, target);
        const bool points = static_cast<int>(near.size()) >= options_.min_tracked_features;
        if (!points && Plain()) {
          s.recognition[static_cast<size_t>(r)] =
              rec.Recognise(RepresentationName(r), Describe(rec.vocabulary, Plain()->descriptors, Plain()->hue));
          unconfirmed = true;
        } else if (static_cast<int>(near.size()) >= options_.recognition_min_points) {
          s.recognition[static_cast<size_t>(r)] =
              rec.Recognise(RepresentationName(r), DescribePoints(rec, foveal_after, near, foveal_image, options_.hue));
          unconfirmed = true;
        }
      }
      if (unconfirmed)
        s.recognition_unconfirmed[static_cast<size_t>(r)] = true;
      else if (confirmed >= options_.recognition_min_points)
        s.recognition[static_cast<size_t>(r)] =
            rec.Recognise(RepresentationName(r), Describe(rec.vocabulary, view.descriptors, view.hue));
    }
    if ((*report)->validated) object_.views[static_cast<size_t>(r)].push_back(std::move(view));
  }
  // The next RBMF hypothesis: the object's tracked features and its candidates.
  if (rbmf) {
    const AccumulatedObject& rep = object_.Get(Representation::kFovealRbmf);
    foveal_candidates_ = rbmf->validated ? AfterPoints(rbmf->candidates) : Carry(foveal_candidates_, Carried());
    const std::vector<int> tracked = rep.TrackedPoints();
    foveal_hypothesis_ = static_cast<int>(tracked.size()) < options_.min_tracked_features
                             ? AllPoints(foveal_after)
                             : Union(tracked, foveal_candidates_);
  } else {
    foveal_hypothesis_ = AllPoints(foveal_after);
  }
  s.timings.push_back({"foveal accumulation", Ms(t0), false});
  const bool validated = (!rbmf || rbmf->validated) && (!sff || sff->validated);
  // The next move's segment is compared with this one (or the last one found before it).
  if (plain && *plain) segment_hue_ = (*plain)->hue;

  // The foveal result is in. The peripheral representation is updated after it: the peripheral
  // RBMF of the move (in the posture of the move), and the object's features carried into the
  // peripheral view of the new posture.
  if (!peripheral_after_computed_) {
    peripheral_after_ = Cloud(moved_frames_, false, "peripheral cloud", s);
    s.timings.back().after_result = true;
  }
  t0 = Clock::now();
  if (!peripheral_report_) {
    peripheral_report_ =
        ValidateHypothesis(peripheral_before_, peripheral_hypothesis_, peripheral_after_,
                           ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), PeripheralValidation());
  }
  if (!peripheral_report_->validated && options_.peripheral_under_foveal_motion && !guessed) {
    peripheral_report_ = ValidateUnderMotion(peripheral_before_, peripheral_hypothesis_, peripheral_after_, motion, v);
  }
  const ValidationReport& peripheral = *peripheral_report_;
  AccumulatedObject& prep = object_.representations[static_cast<size_t>(Representation::kPeripheral)];
  // The hypothesis follows the object: where its points went, and what was confirmed or became a
  // candidate.
  std::vector<int> hypothesis =
      NearPoints(peripheral_after_, peripheral_before_, peripheral_hypothesis_, motion, options_.transfer_radius);
  if (peripheral.validated) {
    prep.Add(peripheral_before_, peripheral_after_, peripheral.confirmed, object_from_world_before,
             object_from_world_after, moves_);
    hypothesis = Union(hypothesis, Union(AfterPoints(peripheral.confirmed), AfterPoints(peripheral.candidates)));
  } else {
    prep.Reindex(
        guessed ? std::vector<FeatureMatch>{}
                : MatchGuided(peripheral_before_, prep.TrackedPoints(), peripheral_after_, motion, options_.transfer));
  }
  peripheral_hypothesis_ = hypothesis;
  {
    LearnedView view = MakeLearnedView(prep, peripheral_after_,
                                       moved_frames_.images[static_cast<size_t>(Index(CameraId::kPeripheralLeft))],
                                       object_from_world_after, moves_, options_.hue);
    if (options_.recogniser) {
      const Recogniser& rec = *options_.recogniser;
      s.recognition[static_cast<size_t>(Representation::kPeripheral)] = rec.Recognise(
          RepresentationName(Representation::kPeripheral), Describe(rec.vocabulary, view.descriptors, view.hue));
    }
    if (peripheral.validated)
      object_.views[static_cast<size_t>(Representation::kPeripheral)].push_back(std::move(view));
  }
  s.timings.push_back({"peripheral validation", Ms(t0), false, true});
  const FeatureCloud peripheral_new = Cloud(frames_, false, "peripheral cloud (new posture)", s);
  s.timings.back().after_result = true;
  t0 = Clock::now();
  prep.Reindex(
      MatchGuided(peripheral_after_, prep.TrackedPoints(), peripheral_new, Isometry3d::Identity(), options_.transfer));
  peripheral_hypothesis_ = NearPoints(peripheral_new, peripheral_after_, peripheral_hypothesis_, Isometry3d::Identity(),
                                      options_.transfer_radius);
  s.timings.push_back({"peripheral transfer", Ms(t0), false, true});

  object_.validated.push_back(validated);
  validated_moves_ += validated;
  s.peripheral_validation = peripheral_report_;
  s.tracking = tracking_report_;
  s.foveal_rbmf = rbmf;
  s.foveal_sff = sff;
  s.peripheral = MakeView(peripheral_after_, {}, &peripheral);
  s.foveal = MakeView(foveal_after, {}, rbmf ? &*rbmf : &*sff);
  foveal_before_ = foveal_after;
  peripheral_before_ = peripheral_new;
  world_from_fovea_before_ = world_from_fovea;
  target_ = target;
  step_ = moves_ >= options_.pushes ? LearningStep::kDone : LearningStep::kReady;
  std::string what = "move " + std::to_string(moves_) + (validated ? " validated" : " not validated");
  if (rbmf) what += "; RBMF " + std::to_string(rbmf->confirmed.size()) + " confirmed";
  if (sff) what += "; SFF " + std::to_string(sff->confirmed.size()) + " confirmed";
  what += "; peripheral " + std::to_string(peripheral.confirmed.size());
  if (plain) {
    char text[160];
    if (!*plain)
      std::snprintf(text, sizeof text, "; no segment (%s)", s.segment_reason.c_str());
    else if (hue_change < 0)
      std::snprintf(text, sizeof text, "; segment %s", segment_learned ? "learned" : "not learned (none before)");
    else
      std::snprintf(text, sizeof text, "; segment %s (hue %.2f from before)",
                    segment_learned ? "learned" : "not learned", hue_change);
    what += text;
  }
  s.message = what + (step_ == LearningStep::kDone ? "; done" : std::string(". ") + kPrompt);
}

}  // namespace saccade
