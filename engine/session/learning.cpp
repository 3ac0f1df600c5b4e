#include "engine/session/learning.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "engine/geometry/stereo.h"
#include "engine/hypotheses/change.h"
#include "engine/recognition/image_views.h"
#include "engine/session/object_views.h"
#include "engine/util/name_table.h"
#include "engine/util/timing.h"

namespace saccade {
namespace {

constexpr const char* kPrompt = "Please move the object I am looking at";
constexpr const char* kShowPrompt = "Please move the object you mean: I do not see it yet";

constexpr NamedValue<LearningStep> kSteps[] = {
    {LearningStep::kStart, "start"},  {LearningStep::kHypotheses, "hypotheses"},
    {LearningStep::kReady, "ready"},  {LearningStep::kTracked, "tracked"},
    {LearningStep::kDone, "done"},    {LearningStep::kFailed, "failed"},
    {LearningStep::kPaused, "paused"}};

constexpr NamedValue<Representation> kRepresentations[] = {{Representation::kPeripheral, "peripheral"},
                                                           {Representation::kFovealRbmf, "foveal_rbmf"},
                                                           {Representation::kFovealSff, "foveal_sff"}};

}  // namespace

const char* StepName(LearningStep step) { return NameIn(kSteps, step); }

const char* RepresentationName(Representation r) { return NameIn(kRepresentations, r); }

std::optional<Representation> RepresentationFromName(std::string_view name) { return ValueIn(kRepresentations, name); }

void SegmentGrid::Check() const { CheckRanges(*this, "segment grid: "); }

void LearningOptions::Check() const {
  perception.Check();
  validation.Check();
  accumulation.Check();
  transfer.Check();
  foveal_reacquire.Check();
  peripheral_reacquire.Check();
  peripheral_under_motion.Check();
  foveal_guided.Check();
  hue.Check();
  change.Check();
  segment.Check();
  segment_grid.Check();
  peripheral_segment_grid.Check();
  moved_segment.Check();
  if (recogniser) recogniser->options.Check();
  CheckRanges(*this, "learning: ");
  if (!foveal_rbmf && !foveal_sff) throw std::invalid_argument("learning: choose at least one foveal filter");
  for (MotionSource m : motion_strategies)
    if (m == MotionSource::kNone) throw std::invalid_argument("learning: \"none\" is no motion strategy");
}

double LearningSnapshot::ResultMs() const {
  double ms = 0;
  for (const auto& t : timings) ms += t.device || t.after_result ? 0 : t.ms;
  return ms;
}

ValidationOptions PeripheralRbmfOptions(const LearningOptions& options) {
  ValidationOptions v = options.validation;
  v.candidates_per_feature = options.peripheral_candidates;
  v.min_confirmed = options.peripheral_min_confirmed;
  return v;
}

LearningSession::LearningSession(const Head& head, HeadActuator& actuator, FrameSource& cameras, Teacher& teacher,
                                 LearningOptions options)
    : head_(head), actuator_(actuator), cameras_(cameras), teacher_(teacher), options_(std::move(options)) {
  options_.Check();
  foveal_validation_ = options_.validation;
  if (options_.foveal_guided.enabled) foveal_validation_.guided = options_.foveal_guided;
  peripheral_validation_ = PeripheralRbmfOptions(options_);
  peripheral_under_motion_ = options_.validation;
  peripheral_under_motion_.guided = options_.peripheral_under_motion;
  peripheral_under_motion_.rigid.ransac.inlier_threshold = options_.peripheral_under_motion.radius;
  peripheral_under_motion_.min_confirmed = options_.peripheral_under_motion_min_features;
  peripheral_under_motion_.min_hypothesis_support = options_.peripheral_under_motion_min_features;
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
  s.motion_source = after_ ? after_->motion.source : MotionSource::kNone;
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

std::shared_ptr<const LearningSnapshot> LearningSession::Step() {
  if (step_ == LearningStep::kDone || step_ == LearningStep::kFailed) return Snapshot();
  LearningSnapshot s;
  if (step_ == LearningStep::kPaused && resume_ == Resume::kGrabAfterShow) {
    // FindByMotion was interrupted: once the cameras give frames again, back to the hypotheses
    // (the teacher shows the object again with another FindByMotion).
    step_ = LearningStep::kHypotheses;
    if (GrabInto(&frames_, "grab", s)) {
      resume_ = Resume::kStep;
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

// ---- Showing the object: what changed where the teacher moved it --------------------------------

bool LearningSession::StepFindByMotion(LearningSnapshot& s) {
  auto t0 = SteadyClock::now();
  const TeacherReply reply = teacher_.Move({0, target_, kShowPrompt});
  s.timings.push_back({"teacher", MsSince(t0), true});
  if (!reply.ok) {
    Fail(s, "the teacher could not move the object: " + reply.error);
    return false;
  }
  // The peripheral pair before the move, its own copy (a frame source may reuse its buffers).
  CameraFrames before;
  for (const CameraId id : {CameraId::kPeripheralLeft, CameraId::kPeripheralRight})
    before.images[static_cast<size_t>(Index(id))] = frames_.Image(id).clone();
  const cv::Mat& before_left = before.Image(CameraId::kPeripheralLeft);
  const JointState before_joints = frames_.joints;
  resume_ = Resume::kGrabAfterShow;
  if (!GrabInto(&frames_, "grab", s)) return false;
  resume_ = Resume::kStep;
  s.frames = frames_;
  const double posture_change = PostureChange(before_joints, frames_.joints);
  if (!SameShape(before_left, frames_.Image(CameraId::kPeripheralLeft)) ||
      posture_change > options_.max_posture_change) {
    Fail(s, "the view before the teacher's move cannot be compared with the view after it (the head moved by up to " +
                std::to_string(posture_change) + " rad, or the images differ in size)");
    return false;
  }
  t0 = SteadyClock::now();
  const StereoGeometry peripheral = HeadStereo(head_, frames_.joints, false);
  PeripheralPerception p =
      PerceivePeripheral(frames_.Image(CameraId::kPeripheralLeft), frames_.Image(CameraId::kPeripheralRight),
                         peripheral, options_.perception);
  FeatureCloud after = FeatureCloud::FromStereo(p.cloud);
  // What changed in the left image (the head has not moved): the region the object left and
  // the one it went to, and of it the part where the object arrived. It stands at the median of
  // the points there above the table, or (too few of them, or only the whole change known) where
  // the region meets the table.
  const cv::Mat changed = ChangedPixels(before_left, frames_.Image(CameraId::kPeripheralLeft), options_.change);
  const std::vector<ChangedRegion> changes = RegionsOfChange(changed, options_.change);
  const std::optional<ChangedRegion> arrived =
      WhereItArrived(changes.front(), changed, before, peripheral, p.hypotheses.table);
  const ChangedRegion& region = arrived ? *arrived : changes.front();
  std::vector<int> moved_points = PointsAboveTable(after, region.mask, p.hypotheses.table);
  table_.reset();
  if (p.hypotheses.table.found) table_ = p.hypotheses.table.plane;
  const std::optional<Eigen::Vector3d> where =
      arrived && static_cast<int>(moved_points.size()) >= options_.show_min_points
          ? MedianPoint(after, moved_points)
          : PlaceChange(region, peripheral, table_, after, moved_points, options_.min_moved_points);
  // Its hypothesis is more than the arrived part: where the object overlaps the place it left the
  // image changed but showed no table before. The changed points above the table around it.
  if (arrived && where && options_.show_points_around)
    moved_points =
        PointsNearVertical(after, PointsAboveTable(after, ChangeAround(*arrived, changes), p.hypotheses.table), *where,
                           options_.perception.hypotheses.up, options_.show_parallax.object_radius);
  s.timings.push_back({"peripheral hypotheses and changes", MsSince(t0), false});
  start_peripheral_ = std::move(after);
  hypotheses_ = std::move(p.hypotheses.hypotheses);
  if (!where) return ShownNothing(region, moved_points, s);
  Hypothesis moved;
  moved.id = static_cast<int>(hypotheses_.size());
  moved.kind = SurfaceKind::kCluster;
  moved.points = moved_points;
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

std::optional<ChangedRegion> LearningSession::WhereItArrived(const ChangedRegion& change, const cv::Mat& changed,
                                                             const CameraFrames& before,
                                                             const StereoGeometry& peripheral,
                                                             const SupportPlane& table) const {
  if (!options_.show_where_it_arrived || !change.found || !table.found) return std::nullopt;
  constexpr CameraId kLeft = CameraId::kPeripheralLeft, kRight = CameraId::kPeripheralRight;
  ChangedRegion arrived =
      ArrivedInPair({before.Image(kLeft), before.Image(kRight)}, {frames_.Image(kLeft), frames_.Image(kRight)}, changed,
                    peripheral, table.plane, options_.show_parallax, options_.change);
  if (!arrived.found) return std::nullopt;
  return arrived;
}

std::vector<int> LearningSession::PointsAboveTable(const FeatureCloud& cloud, const cv::Mat& mask,
                                                   const SupportPlane& table) const {
  std::vector<char> on_table(cloud.size(), 0);
  for (int i : table.points) on_table[static_cast<size_t>(i)] = 1;
  const Eigen::Vector3d up = options_.perception.hypotheses.up.normalized();
  const double floor = table.plane.offset + options_.perception.hypotheses.table_threshold;
  std::vector<int> out;
  for (int i : PointsInMask(cloud, mask)) {
    if (!on_table[static_cast<size_t>(i)] && !(table.found && up.dot(cloud.world[static_cast<size_t>(i)]) < floor))
      out.push_back(i);
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool LearningSession::ShownNothing(const ChangedRegion& region, const std::vector<int>& moved_points,
                                   LearningSnapshot& s) {
  // The scene is the new one now; the hypotheses are those formed in it.
  if (hypotheses_.empty()) {
    Fail(s, "nothing that moved was seen, and the new view has no object hypotheses");
    return false;
  }
  chosen_ = hypotheses_.front().id;
  target_ = hypotheses_.front().centroid;
  s.message = !region.found ? "nothing that moved was seen (" + std::to_string(region.changed_pixels) +
                                  " changed pixels, no region of " + std::to_string(options_.change.min_area) + ")"
                            : "what moved could not be placed (no table seen, and " +
                                  std::to_string(moved_points.size()) + " points where the image changed)";
  s.peripheral = MakeView(start_peripheral_, {});
  return false;
}

// ---- Perceive and choose -------------------------------------------------------------------------

void LearningSession::StepStart(LearningSnapshot& s) {
  if (!GrabInto(&frames_, "grab", s)) return;
  const auto t0 = SteadyClock::now();
  const PeripheralPerception p =
      PerceivePeripheral(frames_.Image(CameraId::kPeripheralLeft), frames_.Image(CameraId::kPeripheralRight),
                         HeadStereo(head_, frames_.joints, false), options_.perception);
  start_peripheral_ = FeatureCloud::FromStereo(p.cloud);
  hypotheses_ = p.hypotheses.hypotheses;
  table_.reset();
  if (p.hypotheses.table.found) table_ = p.hypotheses.table.plane;
  s.timings.push_back({"peripheral hypotheses", MsSince(t0), false});
  if (hypotheses_.empty()) {
    Fail(s, "no object hypotheses in the peripheral view");
    return;
  }
  const Hypothesis* chosen = ChooseHypothesis(s);
  if (!chosen) return;
  chosen_ = chosen->id;
  target_ = chosen->centroid;
  step_ = LearningStep::kHypotheses;
  s.peripheral = MakeView(start_peripheral_, chosen->points);
  s.message = std::to_string(hypotheses_.size()) + " hypotheses; chosen: " + std::to_string(chosen_) + " (" +
              std::to_string(chosen->points.size()) + " points)";
}

const Hypothesis* LearningSession::ChooseHypothesis(LearningSnapshot& s) {
  if (options_.chosen_hypothesis >= 0) {
    for (const auto& h : hypotheses_)
      if (h.id == options_.chosen_hypothesis) return &h;
    Fail(s, "there is no peripheral hypothesis " + std::to_string(options_.chosen_hypothesis) + " (there are " +
                std::to_string(hypotheses_.size()) + ")");
    return nullptr;
  }
  if (options_.use_target_hint) return NearestToHint(s);
  return &hypotheses_.front();  // the largest
}

const Hypothesis* LearningSession::NearestToHint(LearningSnapshot& s) {
  // The hypothesis with the point nearest the hint (a point on or inside the object shown).
  auto distance = [&](const Hypothesis& h) {
    double best = std::numeric_limits<double>::max();
    for (int i : h.points)
      best = std::min(best, (start_peripheral_.world[static_cast<size_t>(i)] - options_.target_hint).norm());
    return best;
  };
  const Hypothesis* chosen = &hypotheses_.front();
  for (const auto& h : hypotheses_) {
    if (distance(h) < distance(*chosen)) chosen = &h;
  }
  const double d = distance(*chosen);
  if (d <= options_.max_hint_distance) return chosen;
  char text[200];
  std::snprintf(text, sizeof(text),
                "no hypothesis within %.0f cm of the point shown (%.3f, %.3f, %.3f): the nearest, %d, has its "
                "nearest point %.0f cm away",
                100 * options_.max_hint_distance, options_.target_hint.x(), options_.target_hint.y(),
                options_.target_hint.z(), chosen->id, 100 * d);
  Fail(s, text);
  return nullptr;
}

// ---- Look: the saccade to the hypothesis and the initial recognition -----------------------------

void LearningSession::StepLook(LearningSnapshot& s) {
  const Hypothesis* chosen = nullptr;
  for (const auto& h : hypotheses_) chosen = h.id == chosen_ ? &h : chosen;
  if (!chosen) throw std::logic_error("learning: the chosen hypothesis is gone");
  if (!LookAtHypothesis(*chosen, s)) return;
  std::optional<LearnedView> plain;  // the plain object's segment, when its points are few
  std::string correction;
  const RecognitionSubject subject = ChooseInitialSubject(*chosen, &plain, &correction, s);
  if (step_ == LearningStep::kFailed || step_ == LearningStep::kPaused) return;
  s.recognised = subject.points;
  if (options_.recogniser) RecogniseInitial(subject, s);
  if (!before_.segment) KeepNextSegment(target_, {}, before_.foveal, subject.points, s);
  step_ = LearningStep::kReady;
  s.peripheral = MakeView(before_.peripheral, before_.peripheral_hypothesis);
  s.foveal = MakeView(before_.foveal, before_.foveal_hypothesis);
  s.message = correction + kPrompt;
}

bool LearningSession::LookAtHypothesis(const Hypothesis& chosen, LearningSnapshot& s) {
  const LookReport look = Look(target_, s);
  if (!look.ok) {
    const std::string why = "could not look at hypothesis " + std::to_string(chosen_) + ": " + look.error;
    if (look.device_fault)
      Pause(s, LearningStep::kHypotheses, why);
    else
      Fail(s, why);
    return false;
  }
  frames_ = look.frames.frames;
  before_.foveal = Cloud(frames_, true, "foveal cloud", s);
  before_.foveal_hypothesis = AllPoints(before_.foveal);
  before_.peripheral = Cloud(frames_, false, "peripheral cloud", s);
  const auto t0 = SteadyClock::now();
  before_.peripheral_hypothesis = NearPoints(before_.peripheral, start_peripheral_, chosen.points,
                                             Isometry3d::Identity(), options_.transfer_radius);
  s.timings.push_back({"hypothesis transfer", MsSince(t0), false});
  before_.fovea = HeadStereo(head_, frames_.joints, true);
  return true;
}

RecognitionSubject LearningSession::ChooseInitialSubject(const Hypothesis& chosen, std::optional<LearnedView>* plain,
                                                         std::string* correction, LearningSnapshot& s) {
  if (!options_.recognise_near_hypothesis) return {RecognisedFrom::kWholeView, before_.foveal_hypothesis, nullptr};
  for (bool corrected = false;;) {
    RecognitionSubject near{RecognisedFrom::kHypothesis,
                            NearPoints(before_.foveal, before_.peripheral, before_.peripheral_hypothesis,
                                       Isometry3d::Identity(), options_.recognition_radius),
                            nullptr};
    segment_hue_.clear();
    before_.segment.reset();
    if (static_cast<int>(near.points.size()) >= options_.min_tracked_features) return near;
    // Too few points near the peripheral hypothesis (a plain or small object, or one found by
    // what changed): what stands where the head looks, its segment when its points are few; the
    // whole view (other objects too) only when that is too little as well.
    std::vector<int> fixation = FixationPoints(before_.foveal, target_);
    cv::Mat mask;
    *plain = SegmentView(frames_, target_, object_.world_from_object.inverse(), s, &mask);
    KeepSegment(*plain, mask);
    if (!*plain && !corrected) {
      // The head looks beside the object: a corrective saccade to the segment nearest.
      if (const auto at = CorrectiveTarget(frames_, target_, s)) {
        char text[160];
        std::snprintf(text, sizeof(text), "a corrective saccade of %.1f cm to the object beside the fixation. ",
                      100 * (*at - target_).norm());
        *correction = text;
        target_ = *at;
        corrected = true;
        if (!LookAtHypothesis(chosen, s)) return {};
        continue;
      }
    }
    if (*plain) segment_hue_ = (*plain)->hue;  // what the moves' segments are compared with
    RecognitionSubject looked = WhereTheHeadLooks(
        std::move(fixation), [plain]() -> const std::optional<LearnedView>& { return *plain; }, Subject());
    if (looked.from == RecognisedFrom::kNothing)
      return {RecognisedFrom::kWholeView, before_.foveal_hypothesis, nullptr};
    return looked;
  }
}

void LearningSession::RecogniseInitial(const RecognitionSubject& foveal, LearningSnapshot& s) const {
  const auto t0 = SteadyClock::now();
  for (Representation r : {Representation::kFovealRbmf, Representation::kFovealSff})
    Recognise(r, foveal, before_.foveal, frames_.Image(CameraId::kFovealLeft), s);
  Recognise(Representation::kPeripheral, {RecognisedFrom::kHypothesis, before_.peripheral_hypothesis, nullptr},
            before_.peripheral, frames_.Image(CameraId::kPeripheralLeft), s);
  s.timings.push_back({"recognition", MsSince(t0), false});
}

void LearningSession::Recognise(Representation r, const RecognitionSubject& subject, const FeatureCloud& cloud,
                                const cv::Mat& bgr, LearningSnapshot& s) const {
  s.recognised_from[static_cast<size_t>(r)] = subject.from;
  if (subject.from == RecognisedFrom::kNothing) return;
  s.recognition[static_cast<size_t>(r)] = Answer(r, subject, cloud, bgr);
}

RecognitionAnswer LearningSession::Answer(Representation r, const RecognitionSubject& subject,
                                          const FeatureCloud& cloud, const cv::Mat& bgr) const {
  const Recogniser& rec = *options_.recogniser;
  const Appearance a = subject.view ? Describe(rec.vocabulary, subject.view->descriptors, subject.view->hue)
                                    : DescribePoints(rec, cloud, subject.points, bgr, options_.hue);
  return rec.Recognise(RepresentationName(r), a);
}

void LearningSession::RecogniseAfterMove(Representation r, const LearnedView* pending,
                                         const LearnedView* pending_segment,
                                         const std::function<RecognitionSubject()>& otherwise,
                                         const FeatureCloud& cloud, const cv::Mat& bgr, LearningSnapshot& s) const {
  std::optional<LearnedView> accumulated;
  const RecognitionSubject subject = AfterMoveSubject(r, pending, pending_segment, &accumulated, otherwise);
  Recognise(r, subject, cloud, bgr, s);
  if (!options_.segment_every_view || subject.from != RecognisedFrom::kAccumulated) return;
  // Both descriptions of the object were confirmed by its moves; the one that a stored view
  // resembles more is the one that describes it as it was learned.
  const std::optional<LearnedView> segments = MovedSegmentsSubject(r, pending_segment);
  if (!segments) return;
  RecognitionAnswer by_segments = Answer(r, {RecognisedFrom::kMovedSegments, {}, &*segments}, cloud, bgr);
  std::optional<RecognitionAnswer>& answer = s.recognition[static_cast<size_t>(r)];
  if (by_segments.object < 0 || (answer && answer->object >= 0 && answer->distance <= by_segments.distance)) return;
  answer = std::move(by_segments);
  s.recognised_from[static_cast<size_t>(r)] = RecognisedFrom::kMovedSegments;
}

std::optional<LearnedView> LearningSession::AccumulatedSubject(Representation r, const LearnedView* pending,
                                                               int min_features) const {
  if (!options_.recognise_accumulated) return std::nullopt;
  std::vector<const LearnedView*> views;
  for (const LearnedView& v : object_.views[static_cast<size_t>(r)])
    if (!v.segment) views.push_back(&v);
  if (pending) views.push_back(pending);
  if (views.empty()) return std::nullopt;
  LearnedView accumulated = AccumulatedFeatures(object_.Get(r), views);
  if (accumulated.descriptors.rows < std::max(1, min_features)) return std::nullopt;
  return accumulated;
}

int LearningSession::FovealMinAccumulated() const {
  return std::max(options_.recognition_min_points, options_.recognition_min_confirmed);
}

int LearningSession::MinAccumulated(Representation r) const {
  return r == Representation::kPeripheral ? options_.recognition_min_points : FovealMinAccumulated();
}

std::optional<LearnedView> LearningSession::MovedSegmentsSubject(Representation r,
                                                                 const LearnedView* pending_segment) const {
  if (!options_.segment_by_motion) return std::nullopt;
  std::vector<const LearnedView*> segments;
  for (const LearnedView& v : object_.views[static_cast<size_t>(r)])
    if (v.segment) segments.push_back(&v);
  if (pending_segment) segments.push_back(pending_segment);
  if (segments.empty()) return std::nullopt;
  LearnedView together = UnionOfViews(segments);
  if (together.descriptors.rows < options_.recognition_min_points) return std::nullopt;
  return together;
}

RecognitionSubject LearningSession::AfterMoveSubject(Representation r, const LearnedView* pending,
                                                     const LearnedView* pending_segment,
                                                     std::optional<LearnedView>* accumulated,
                                                     const std::function<RecognitionSubject()>& otherwise) const {
  *accumulated = AccumulatedSubject(r, pending, MinAccumulated(r));
  if (*accumulated) return OfAccumulated(**accumulated);
  *accumulated = MovedSegmentsSubject(r, pending_segment);
  if (*accumulated) return {RecognisedFrom::kMovedSegments, {}, &**accumulated};
  return otherwise();
}

SubjectOptions LearningSession::Subject() const {
  return {options_.min_tracked_features, options_.recognition_min_points, options_.recognition_min_confirmed,
          options_.recognise_unconfirmed};
}

// ---- Wait for the move, find the motion ----------------------------------------------------------

void LearningSession::StepMove(LearningSnapshot& s) {
  if (resume_ != Resume::kGrabAfterMove && !AskTheTeacher(s)) return;
  // The view before the move (same posture), to see where the object went if it is not tracked.
  const CameraFrames before = frames_;
  resume_ = Resume::kGrabAfterMove;  // the move is made: a resumed step grabs again, without asking
  if (!GrabInto(&frames_, "grab", s)) return;
  resume_ = Resume::kStep;
  MoveEvidence evidence(
      before, frames_, before_.foveal, before_.foveal_hypothesis, before_.peripheral, before_.peripheral_hypothesis,
      target_, HeadStereo(head_, frames_.joints, false),
      [this, &s](bool foveal, const char* stage) { return Cloud(frames_, foveal, stage, s); }, s.timings);
  const saccade::MotionFinding found = FindMotion(options_.motion_strategies, evidence, MotionSearch());
  after_ =
      AfterMove{frames_, std::nullopt, found.estimate, evidence.FovealTrackingIfMade(), evidence.peripheral_tracking};
  s.tracking = after_->tracking;
  s.peripheral_validation = after_->peripheral_tracking;
  if (!found.estimate.Found()) {
    MoveNotFollowed(evidence, found.why_not, s);
    return;
  }
  step_ = LearningStep::kTracked;
  s.foveal = MakeView(evidence.FovealAfter(), {}, after_->tracking ? &*after_->tracking : nullptr);
  if (evidence.HasPeripheralAfter())
    s.peripheral =
        MakeView(evidence.PeripheralAfter(), {}, after_->peripheral_tracking ? &*after_->peripheral_tracking : nullptr);
  after_->peripheral = evidence.TakePeripheralAfter();
  const MotionEstimate& m = after_->motion;
  const double cm = 100 * (m.motion * target_ - target_).norm();
  char text[200];
  if (m.source == MotionSource::kChange)
    std::snprintf(text, sizeof(text),
                  "move %d: the object was not tracked; the image changed %.1f cm from where it stood; looking there",
                  moves_, cm);
  else if (m.source == MotionSource::kWeakTracking)
    std::snprintf(text, sizeof(text),
                  "move %d: %d features followed the object %.1f cm, too few to validate it; looking there", moves_,
                  m.support, cm);
  else
    std::snprintf(text, sizeof(text), "move %d: the object moved %.1f cm (found in the %s view); looking at it again",
                  moves_, cm, MotionSourceName(m.source));
  s.message = text;
}

bool LearningSession::AskTheTeacher(LearningSnapshot& s) {
  const auto t0 = SteadyClock::now();
  ++moves_;
  const TeacherReply reply = teacher_.Move({moves_, target_, kPrompt});
  s.timings.push_back({"teacher", MsSince(t0), true});
  if (reply.ok) return true;
  --moves_;
  Fail(s, "the teacher could not move the object: " + reply.error);
  return false;
}

MotionFindingOptions LearningSession::MotionSearch() const {
  MotionFindingOptions o;
  o.validation = &options_.validation;
  o.peripheral = &peripheral_validation_;
  o.change = &options_.change;
  o.table = table_;
  o.min_moved_points = options_.min_moved_points;
  o.max_posture_change = options_.max_posture_change;
  o.lost_change_margin = options_.lost_change_margin;
  return o;
}

void LearningSession::MoveNotFollowed(MoveEvidence& evidence, const std::string& why_not, LearningSnapshot& s) {
  // Nothing moved, or the object was lost: not validated; the clouds before the move stay the
  // reference for the next one.
  object_.validated.push_back(false);
  step_ = moves_ >= options_.pushes ? LearningStep::kDone : LearningStep::kReady;
  s.message = "move " + std::to_string(moves_) + " not validated: the object's motion was not found (" + why_not + ")";
  s.peripheral = MakeView(before_.peripheral, before_.peripheral_hypothesis);
  s.foveal = MakeView(before_.foveal, before_.foveal_hypothesis);
  if (!options_.recogniser) return;
  // The object was not followed: what the head still looks at, where it stood, is recognised as
  // the initial hypothesis was.
  const FeatureCloud& cloud = evidence.FovealAfter();
  std::optional<std::optional<LearnedView>> plain;
  const SegmentSource segment = [&]() -> const std::optional<LearnedView>& {
    if (!plain) plain = SegmentView(frames_, target_, object_.world_from_object.inverse(), s);
    return *plain;
  };
  const RecognitionSubject looked = ChooseSubjectAfterMove(
      false, nullptr, [&] { return FixationPoints(cloud, target_); }, segment, Subject());
  for (Representation r : {Representation::kFovealRbmf, Representation::kFovealSff})
    RecogniseAfterMove(
        r, nullptr, nullptr, [&] { return looked; }, cloud, frames_.Image(CameraId::kFovealLeft), s);
  const std::optional<LearnedView> peripheral =
      AccumulatedSubject(Representation::kPeripheral, nullptr, options_.recognition_min_points);
  if (peripheral) Recognise(Representation::kPeripheral, OfAccumulated(*peripheral), before_.peripheral, {}, s);
}

// ---- Validate and accumulate (after the saccade to where the object went) ------------------------

void LearningSession::StepValidate(LearningSnapshot& s) {
  if (!after_) throw std::logic_error("learning: no move to validate");
  const Eigen::Vector3d target = after_->motion.motion * target_;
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
  FeatureCloud foveal_after = Cloud(frames_, true, "foveal cloud", s);
  const StereoGeometry fovea = HeadStereo(head_, frames_.joints, true);
  const FovealValidation v = ValidateFoveal(foveal_after, fovea, s);
  const Isometry3d object_from_world_before = object_.world_from_object.inverse();
  object_.world_from_object = v.motion * object_.world_from_object;
  const std::vector<int> foveal_object_before = FovealObjectPointsBefore(v);
  SegmentOutcome segment = AccumulateFoveal(v, foveal_after, target, object_from_world_before, s);
  const bool validated = v.Validated();
  object_.validated.push_back(validated);
  validated_moves_ += validated;
  s.tracking = after_->tracking;
  s.foveal_rbmf = v.rbmf;
  s.foveal_sff = v.sff;
  s.foveal = MakeView(foveal_after, {}, v.rbmf ? &*v.rbmf : &*v.sff);
  // The foveal result is in: shown now. The peripheral representation and the segments are
  // updated after it.
  PublishFovealResult(v, s);
  const ValidationReport& peripheral = UpdatePeripheral(v, foveal_object_before, object_from_world_before, &segment, s);
  TransferPeripheral(!v.where_only, foveal_after, s);
  LearnMovedPartBesideFeatures(v, object_from_world_before, &segment, s);
  LearnPeripheralMovedSegment(object_from_world_before, &segment, s);
  KeepNextSegment(target, segment, foveal_after, FovealObjectPoints(), s);
  s.peripheral_validation = peripheral;
  s.peripheral = MakeView(*after_->peripheral, {}, &peripheral);
  before_.foveal = foveal_after;
  before_.fovea = fovea;
  target_ = target;
  step_ = moves_ >= options_.pushes ? LearningStep::kDone : LearningStep::kReady;
  s.message = ValidationMessage(v, peripheral, segment, s);
}

LearningSession::FovealValidation LearningSession::ValidateFoveal(FeatureCloud& after, const StereoGeometry& fovea,
                                                                  LearningSnapshot& s) {
  const ValidationOptions& v = options_.validation;
  // The change of viewpoint of the left foveal camera, for the SFF.
  const Isometry3d after_from_before = fovea.world_from_left.inverse() * before_.fovea.world_from_left;
  FovealValidation out;
  out.motion = after_->motion.motion;
  // After a move that was not tracked the motion only says where the object went: unless the
  // foveal RBMF finds the motion, nothing is carried by it.
  out.where_only = after_->motion.where_only;
  // Both filters match all the features before the move to those after it: once.
  auto t0 = SteadyClock::now();
  const std::vector<FeatureMatch> matches =
      MatchFeatures(before_.foveal.descriptors, after.descriptors, {}, v.matching);
  s.timings.push_back({"foveal matching", MsSince(t0), false});
  // The table where the head saw it after the move.
  const std::optional<PlaneModel> table_after = FovealTable(after);
  const auto drop_on_table = [&](ValidationReport& report) {
    if (table_after) DropOnPlane(after, *table_after, options_.foveal_table_band, report);
  };
  if (options_.foveal_rbmf) {
    t0 = SteadyClock::now();
    out.rbmf = ValidateHypothesis(before_.foveal, before_.foveal_hypothesis, after, ValidationFilter::kRigidBodyMotion,
                                  after_from_before, foveal_validation_, &matches);
    if (out.rbmf->validated) {
      out.motion = out.rbmf->motion;
      out.where_only = false;
    }
    s.timings.push_back({"foveal RBMF", MsSince(t0), false});
    if (out.rbmf->validated && options_.foveal_image_tracking.enabled) {
      FindAgainInFovea(*out.rbmf, after, fovea, s);
      if (options_.foveal_image_tracking.backward) FindBeforeInFovea(*out.rbmf, after, fovea, s);
    }
    drop_on_table(*out.rbmf);
  }
  if (options_.foveal_sff) {
    t0 = SteadyClock::now();
    out.sff = ValidateHypothesis(before_.foveal, AllPoints(before_.foveal), after, ValidationFilter::kStaticFeature,
                                 after_from_before, foveal_validation_, &matches);
    drop_on_table(*out.sff);
    s.timings.push_back({"foveal SFF", MsSince(t0), false});
  }
  return out;
}

std::optional<PlaneModel> LearningSession::FovealTable(const FeatureCloud& cloud) const {
  if (!options_.foveal_off_table || !table_) return std::nullopt;
  const HypothesisOptions& h = options_.perception.hypotheses;
  return PlaneInCloud(cloud, *table_, h.table_threshold, h.min_table_points);
}

void LearningSession::FindAgainInFovea(ValidationReport& rbmf, FeatureCloud& after, const StereoGeometry& fovea,
                                       LearningSnapshot& s) const {
  const auto t0 = SteadyClock::now();
  ConfirmFoundAgain({&before_.foveal, before_.fovea}, before_.foveal_hypothesis, fovea, after,
                    options_.perception.matching, options_.foveal_image_tracking, rbmf);
  s.timings.push_back({"foveal search in the images", MsSince(t0), false});
}

void LearningSession::FindBeforeInFovea(ValidationReport& rbmf, const FeatureCloud& after, const StereoGeometry& fovea,
                                        LearningSnapshot& s) {
  const auto t0 = SteadyClock::now();
  ConfirmFoundBefore({&after, fovea}, before_.fovea, before_.foveal, options_.perception.matching,
                     options_.foveal_image_tracking, rbmf);
  s.timings.push_back({"foveal search in the images before the move", MsSince(t0), false});
}

LearningSession::SegmentOutcome LearningSession::AccumulateFoveal(const FovealValidation& v, const FeatureCloud& after,
                                                                  const Eigen::Vector3d& target,
                                                                  const Isometry3d& object_from_world_before,
                                                                  LearningSnapshot& s) {
  const auto t0 = SteadyClock::now();
  const Isometry3d object_from_world_after = object_.world_from_object.inverse();
  // A filter that did not validate loses nothing: its tracked features are carried over by the
  // object's motion.
  std::optional<std::vector<FeatureMatch>> carried;
  auto Carried = [&]() -> const std::vector<FeatureMatch>& {
    if (!carried)
      carried = v.where_only ? std::vector<FeatureMatch>{}
                             : MatchGuided(before_.foveal, {}, after, v.motion, options_.validation.guided);
    return *carried;
  };
  const cv::Mat& image = frames_.Image(CameraId::kFovealLeft);
  // A plain object (few features in the view): its segment where the head looks, made once.
  SegmentOutcome segment;
  cv::Mat segment_mask;
  const SegmentSource plain = [&]() -> const std::optional<LearnedView>& {
    if (!segment.plain) {
      segment.plain = SegmentView(frames_, target, object_from_world_after, s, &segment_mask);
      if (*segment.plain && (*segment.plain)->descriptors.rows < options_.recognition_min_points)
        segment.plain->reset();
    }
    return *segment.plain;
  };
  // The part of the segment before the move that moved with it, made once.
  const SegmentSource moved = [&]() -> const std::optional<LearnedView>& {
    if (!segment.moved) {
      const auto t_moved = SteadyClock::now();
      segment.moved = MovedSegmentView(object_from_world_before, &segment);
      s.timings.push_back({"foveal moved segment", MsSince(t_moved), false});
    }
    return *segment.moved;
  };
  for (const auto& [report, r] : v.Reports()) {
    if (!*report) continue;
    AccumulatedObject& rep = object_.representations[static_cast<size_t>(r)];
    if ((*report)->validated)
      rep.Add(before_.foveal, after, (*report)->confirmed, object_from_world_before, object_from_world_after, moves_);
    else
      rep.Reindex(Carried());
    if (!v.where_only) rep.Reacquire(after, object_.world_from_object, options_.foveal_reacquire, moves_);
    LearnedView view = MakeLearnedView(rep, after, image, object_from_world_after, moves_, options_.hue);
    // A plain object (too few of its features in the view, the move not validated): the part of
    // its segment before the move that moved is the view (segment_by_motion), and the segment after
    // the move is what the next move is compared with; else the segment after the move is the
    // view, learned when it shows the object seen before the move (its hue).
    const bool plain_view = view.descriptors.rows < options_.min_tracked_features && !(*report)->validated;
    if (plain_view && options_.segment_by_motion) {
      if (moved()) {
        object_.views[static_cast<size_t>(r)].push_back(*moved());
        segment.learned = true;
        segment.moved_learned[static_cast<size_t>(r)] = true;
      }
      plain();
    } else if (plain_view && plain()) {
      LearnSegment(r, *plain(), &segment);
    }
    if (options_.recogniser) {
      // The part of the segment that this move moved is recognised beside the features it
      // confirmed: both are this move's (without a recogniser it is made after the result).
      const LearnedView* moved_now =
          (*report)->validated && options_.segment_every_view
              ? MovedPartBesideFeatures(object_from_world_before, &segment, /*after_result=*/false, s)
              : nullptr;
      RecogniseAfterMove(
          r, (*report)->validated ? &view : nullptr, moved_now,
          [&] {
            return ChooseSubjectAfterMove(
                true, &view, [&] { return FixationPoints(after, target); }, plain, Subject());
          },
          after, image, s);
    }
    if ((*report)->validated) object_.views[static_cast<size_t>(r)].push_back(std::move(view));
  }
  NextFovealHypothesis(v, after, Carried);
  s.timings.push_back({"foveal accumulation", MsSince(t0), false});
  // The next move's segment is compared with this one (or the last one found before it).
  if (segment.plain && *segment.plain) segment_hue_ = (*segment.plain)->hue;
  segment.plain_mask = segment_mask;
  return segment;
}

std::optional<LearnedView> LearningSession::MovedSegmentView(const Isometry3d& object_from_world_before,
                                                             SegmentOutcome* segment) const {
  if (!options_.segment_by_motion || !after_ || !table_) return std::nullopt;
  if (!before_.segment) {
    segment->moved_reason = "no segment before the move";
    return std::nullopt;
  }
  const BeforeMove::Segment& before = *before_.segment;
  const CameraFrames& moved = after_->frames;
  const cv::Mat& now = moved.Image(CameraId::kFovealLeft);
  if (PostureChange(moved.joints, before.joints) > options_.max_posture_change || now.size() != before.image.size() ||
      now.type() != before.image.type()) {
    segment->moved_reason = "the head moved between the segment and the grab after the move";
    return std::nullopt;
  }
  const MovedSegment part = MovedPartOfSegment(before.mask, before.image, now, options_.moved_segment);
  segment->moved_share = part.moved;
  if (!part.found) {
    segment->moved_reason = part.reason;
    return std::nullopt;
  }
  LearnedView view = MaskView(before.image, part.mask, before_.fovea, *table_, target_, object_from_world_before,
                              moves_, options_.segment_grid, options_.hue);
  if (view.descriptors.rows < options_.recognition_min_points) {
    segment->moved_reason = "too few grid points in the part that moved";
    return std::nullopt;
  }
  segment->moved_mask = part.mask;
  return view;
}

void LearningSession::KeepSegment(const std::optional<LearnedView>& view, const cv::Mat& mask) {
  if (!options_.segment_by_motion || !view || mask.empty()) {
    before_.segment.reset();
    return;
  }
  before_.segment = BeforeMove::Segment{mask, frames_.Image(CameraId::kFovealLeft),
                                        frames_.Image(CameraId::kPeripheralLeft), frames_.joints};
}

void LearningSession::LearnMovedPartBesideFeatures(const FovealValidation& v,
                                                   const Isometry3d& object_from_world_before, SegmentOutcome* segment,
                                                   LearningSnapshot& s) {
  if (!options_.segment_every_view || !options_.segment_by_motion) return;
  std::vector<Representation> wanting;
  for (const auto& [report, r] : v.Reports())
    if (*report && !segment->moved_learned[static_cast<size_t>(r)]) wanting.push_back(r);
  if (wanting.empty()) return;
  const LearnedView* moved = MovedPartBesideFeatures(object_from_world_before, segment, /*after_result=*/true, s);
  if (!moved) return;
  for (Representation r : wanting) {
    object_.views[static_cast<size_t>(r)].push_back(*moved);
    segment->moved_learned[static_cast<size_t>(r)] = true;
  }
  segment->learned = true;
}

const LearnedView* LearningSession::MovedPartBesideFeatures(const Isometry3d& object_from_world_before,
                                                            SegmentOutcome* segment, bool after_result,
                                                            LearningSnapshot& s) const {
  if (!segment->moved && !segment->moved_beside_features) {
    // Made here only to stand beside the features: when no part moved, the message says nothing.
    segment->moved_beside_features = true;
    const auto t0 = SteadyClock::now();
    SegmentOutcome made;
    std::optional<LearnedView> view = MovedSegmentView(object_from_world_before, &made);
    s.timings.push_back({"foveal moved segment", MsSince(t0), false, after_result});
    if (view) {
      segment->moved = std::move(view);
      segment->moved_share = made.moved_share;
      segment->moved_mask = made.moved_mask;
    }
  }
  return segment->moved && *segment->moved ? &**segment->moved : nullptr;
}

void LearningSession::KeepNextSegment(const Eigen::Vector3d& at, const SegmentOutcome& segment,
                                      const FeatureCloud& cloud, const std::vector<int>& object_points,
                                      LearningSnapshot& s) {
  if (segment.plain) {
    KeepSegment(*segment.plain, segment.plain_mask);
    return;
  }
  before_.segment.reset();
  if (!options_.segment_every_view || !options_.segment_by_motion || moves_ >= options_.pushes) return;
  cv::Mat mask;
  const size_t timed = s.timings.size();
  const std::optional<LearnedView> view = SegmentView(frames_, at, object_.world_from_object.inverse(), s, &mask);
  for (size_t i = timed; i < s.timings.size(); ++i) s.timings[i].after_result = true;
  // The head may look at a neighbour of the object: a segment that does not hold the object's own
  // points is not the object's, and the part of it that the move changes would be the neighbour.
  if (view && HoldsMostOf(mask, cloud, object_points)) KeepSegment(view, mask);
}

bool LearningSession::HoldsMostOf(const cv::Mat& mask, const FeatureCloud& cloud, const std::vector<int>& points) {
  if (static_cast<int>(points.size()) < kMinPointsToCheckASegment) return true;
  int inside = 0;
  for (int p : points) inside += InMask(cloud.image[static_cast<size_t>(p)], mask);
  return 2 * inside >= static_cast<int>(points.size());
}

void LearningSession::LearnSegment(Representation r, const LearnedView& plain, SegmentOutcome* segment) {
  if (!segment_hue_.empty() && segment_hue_.size() == plain.hue.size())
    segment->hue_change = ChiSquare(segment_hue_, plain.hue);
  if (segment->hue_change >= 0 && segment->hue_change <= options_.segment_max_hue_distance) {
    object_.views[static_cast<size_t>(r)].push_back(plain);
    segment->learned = true;
  }
}

void LearningSession::NextFovealHypothesis(const FovealValidation& v, const FeatureCloud& after,
                                           const std::function<const std::vector<FeatureMatch>&()>& carried) {
  // The next RBMF hypothesis: the whole view (foveal_whole_view_hypothesis), else the object's
  // tracked features and its candidates.
  if (!v.rbmf || options_.foveal_whole_view_hypothesis) {
    before_.foveal_hypothesis = AllPoints(after);
    return;
  }
  foveal_candidates_ = v.rbmf->validated ? AfterPoints(v.rbmf->candidates) : Carry(foveal_candidates_, carried());
  const std::vector<int> tracked = object_.Get(Representation::kFovealRbmf).TrackedPoints();
  before_.foveal_hypothesis = static_cast<int>(tracked.size()) < options_.min_tracked_features
                                  ? AllPoints(after)
                                  : Union(tracked, foveal_candidates_);
}

const ValidationReport& LearningSession::UpdatePeripheral(const FovealValidation& v,
                                                          const std::vector<int>& foveal_object_before,
                                                          const Isometry3d& object_from_world_before,
                                                          SegmentOutcome* segment, LearningSnapshot& s) {
  // The peripheral RBMF of the move (in the posture of the move) when the search did not make it,
  // else under the foveal motion; the object's features carried by its motion when it fails.
  AfterMove& moved = *after_;
  if (!moved.peripheral) {
    moved.peripheral = Cloud(moved.frames, false, "peripheral cloud", s);
    s.timings.back().after_result = true;
  }
  FeatureCloud& after = *moved.peripheral;
  const auto t0 = SteadyClock::now();
  if (!moved.peripheral_tracking)
    moved.peripheral_tracking =
        ValidateHypothesis(before_.peripheral, before_.peripheral_hypothesis, after, ValidationFilter::kRigidBodyMotion,
                           Isometry3d::Identity(), peripheral_validation_);
  // Under the foveal motion the hypothesis holds what the fovea knows of the object before the
  // move as well: the first move's peripheral hypothesis is the peripheral one of the first view
  // alone, often a few points, or none when the object shown had no hypothesis of its own.
  if (options_.peripheral_near_foveal && !v.where_only)
    before_.peripheral_hypothesis = Union(
        before_.peripheral_hypothesis, PeripheralNearFoveal(before_.peripheral, before_.foveal, foveal_object_before));
  // The peripheral RBMF's own motion, fitted to a few peripheral points, is kept when as many
  // features follow it as the foveal filters need; else the fovea's, validated by many more.
  const bool own_validated = moved.peripheral_tracking->validated;
  const bool own_is_weak = !own_validated || static_cast<int>(moved.peripheral_tracking->confirmed.size()) <
                                                 options_.validation.min_confirmed;
  if (own_is_weak && options_.peripheral_under_foveal_motion && !v.where_only) {
    ValidationReport under = ValidateUnderMotion(before_.peripheral, before_.peripheral_hypothesis, after, v.motion,
                                                 peripheral_under_motion_);
    if (under.validated || !own_validated) moved.peripheral_tracking = std::move(under);
  }
  if (moved.peripheral_tracking->validated && options_.peripheral_image_tracking.enabled) {
    // The head did not move during the push: one geometry before and after it.
    const StereoGeometry g = HeadStereo(head_, moved.frames.joints, false);
    ConfirmFoundAgain({&before_.peripheral, g}, before_.peripheral_hypothesis, g, after, options_.perception.matching,
                      options_.peripheral_image_tracking, *moved.peripheral_tracking);
    if (options_.peripheral_image_tracking.backward)
      ConfirmFoundBefore({&after, g}, g, before_.peripheral, options_.perception.matching,
                         options_.peripheral_image_tracking, *moved.peripheral_tracking);
  }
  const ValidationReport& peripheral = *moved.peripheral_tracking;
  AccumulatedObject& rep = object_.representations[static_cast<size_t>(Representation::kPeripheral)];
  const Isometry3d object_from_world_after = object_.world_from_object.inverse();
  // The hypothesis follows the object: where its points went, and what was confirmed or became a
  // candidate.
  std::vector<int> hypothesis =
      NearPoints(after, before_.peripheral, before_.peripheral_hypothesis, v.motion, options_.transfer_radius);
  if (peripheral.validated) {
    rep.Add(before_.peripheral, after, peripheral.confirmed, object_from_world_before, object_from_world_after, moves_);
    hypothesis = Union(hypothesis, Union(AfterPoints(peripheral.confirmed), AfterPoints(peripheral.candidates)));
  } else {
    rep.Reindex(v.where_only
                    ? std::vector<FeatureMatch>{}
                    : MatchGuided(before_.peripheral, rep.TrackedPoints(), after, v.motion, options_.transfer));
  }
  if (!v.where_only) rep.Reacquire(after, object_.world_from_object, options_.peripheral_reacquire, moves_);
  before_.peripheral_hypothesis = hypothesis;
  LearnedView view = MakeLearnedView(rep, after, moved.frames.Image(CameraId::kPeripheralLeft), object_from_world_after,
                                     moves_, options_.hue);
  // The peripheral answer is of the accumulated features or the moved segments, else of the
  // tracked features, however few; an object none of whose features is tracked has no answer.
  if (options_.recogniser)
    RecogniseAfterMove(
        Representation::kPeripheral, peripheral.validated ? &view : nullptr,
        PeripheralMovedSegment(object_from_world_before, segment, s), [&] { return OfTracked(view); }, after, {}, s);
  if (peripheral.validated) object_.views[static_cast<size_t>(Representation::kPeripheral)].push_back(std::move(view));
  s.timings.push_back({"peripheral validation", MsSince(t0), false, true});
  return peripheral;
}

const LearnedView* LearningSession::PeripheralMovedSegment(const Isometry3d& object_from_world_before,
                                                           SegmentOutcome* segment, LearningSnapshot& s) const {
  // A segment's view has a hue histogram: a monochrome peripheral camera gives none.
  if (!options_.peripheral_segments || !segment->moved || !*segment->moved || segment->moved_mask.empty() ||
      !before_.segment || before_.segment->peripheral_image.type() != CV_8UC3 || !table_)
    return nullptr;
  if (!segment->peripheral_moved) {
    const auto t0 = SteadyClock::now();
    const BeforeMove::Segment& before = *before_.segment;
    // The foveal and the peripheral images before the move are of one posture: the moved part
    // stands where it did in both.
    const StereoGeometry periphery = HeadStereo(head_, before.joints, false);
    const cv::Mat mask = CarryMask(segment->moved_mask, before_.fovea, periphery, table_->normal, target_);
    segment->peripheral_moved.emplace();
    if (!mask.empty() && mask.size() == before.peripheral_image.size()) {
      LearnedView view = MaskView(before.peripheral_image, mask, periphery, *table_, target_, object_from_world_before,
                                  moves_, options_.peripheral_segment_grid, options_.hue);
      if (view.descriptors.rows >= options_.recognition_min_points) *segment->peripheral_moved = std::move(view);
    }
    s.timings.push_back({"peripheral moved segment", MsSince(t0), false, true});
  }
  return *segment->peripheral_moved ? &**segment->peripheral_moved : nullptr;
}

void LearningSession::LearnPeripheralMovedSegment(const Isometry3d& object_from_world_before, SegmentOutcome* segment,
                                                  LearningSnapshot& s) {
  const auto& learned = segment->moved_learned;
  if (std::none_of(learned.begin(), learned.end(), [](bool in_r) { return in_r; })) return;
  if (const LearnedView* view = PeripheralMovedSegment(object_from_world_before, segment, s))
    object_.views[static_cast<size_t>(Representation::kPeripheral)].push_back(*view);
}

void LearningSession::TransferPeripheral(bool pose_known, const FeatureCloud& foveal, LearningSnapshot& s) {
  // The object's features carried into the peripheral view of the new posture (the scene did not
  // move: only the head).
  const FeatureCloud peripheral_new = Cloud(frames_, false, "peripheral cloud (new posture)", s);
  s.timings.back().after_result = true;
  const auto t0 = SteadyClock::now();
  AccumulatedObject& rep = object_.representations[static_cast<size_t>(Representation::kPeripheral)];
  const FeatureCloud& moved = *after_->peripheral;
  rep.Reindex(MatchGuided(moved, rep.TrackedPoints(), peripheral_new, Isometry3d::Identity(), options_.transfer));
  if (pose_known) rep.Reacquire(peripheral_new, object_.world_from_object, options_.peripheral_reacquire, moves_);
  before_.peripheral_hypothesis = NearPoints(peripheral_new, moved, before_.peripheral_hypothesis,
                                             Isometry3d::Identity(), options_.transfer_radius);
  if (pose_known && options_.peripheral_near_foveal)
    before_.peripheral_hypothesis =
        Union(before_.peripheral_hypothesis, PeripheralNearFoveal(peripheral_new, foveal, FovealObjectPoints()));
  s.timings.push_back({"peripheral transfer", MsSince(t0), false, true});
  before_.peripheral = peripheral_new;
}

std::vector<int> LearningSession::FovealObjectPoints() const {
  // The RBMF's features when it runs (its precision is the higher), else the SFF's.
  const Representation r = options_.foveal_rbmf ? Representation::kFovealRbmf : Representation::kFovealSff;
  return object_.Get(r).TrackedPoints();
}

std::vector<int> LearningSession::PeripheralNearFoveal(const FeatureCloud& peripheral, const FeatureCloud& foveal,
                                                       const std::vector<int>& foveal_points) const {
  // Both clouds are of one posture: no motion between them.
  return NearPoints(peripheral, foveal, foveal_points, Isometry3d::Identity(), options_.transfer_radius);
}

std::vector<int> LearningSession::FovealObjectPointsBefore(const FovealValidation& v) const {
  // What the object's model tracked in the view before the move, and what the move confirmed
  // there (at the first move the model is still empty).
  std::vector<int> points = FovealObjectPoints();
  const std::optional<ValidationReport>& report = options_.foveal_rbmf ? v.rbmf : v.sff;
  if (report && report->validated) points = Union(std::move(points), BeforePoints(report->confirmed));
  return points;
}

void LearningSession::PublishFovealResult(const FovealValidation& v, const LearningSnapshot& s) {
  if (!on_foveal_result_) return;
  LearningSnapshot result = s;
  result.frames = frames_;
  result.message = FovealMessage(v) + "; the peripheral view follows";
  Publish(std::move(result));
  on_foveal_result_(Snapshot());
}

std::string LearningSession::FovealMessage(const FovealValidation& v) const {
  std::string what = "move " + std::to_string(moves_) + (v.Validated() ? " validated" : " not validated");
  // Why a filter refused the move, in its own words: the teacher sees whether the object did not
  // move, moved too far or showed too few features.
  std::string refusals;
  for (const auto& [report, r] : v.Reports()) {
    if (!*report || (*report)->validated || (*report)->reason.empty()) continue;
    refusals += (refusals.empty() ? "" : "; ") + std::string(r == Representation::kFovealRbmf ? "RBMF: " : "SFF: ") +
                (*report)->reason;
  }
  if (!refusals.empty()) what += " (" + refusals + ")";
  if (v.rbmf) what += "; RBMF " + std::to_string(v.rbmf->confirmed.size()) + " confirmed";
  if (v.sff) what += "; SFF " + std::to_string(v.sff->confirmed.size()) + " confirmed";
  return what;
}

std::string LearningSession::ValidationMessage(const FovealValidation& v, const ValidationReport& peripheral,
                                               const SegmentOutcome& segment, const LearningSnapshot& s) const {
  std::string what = FovealMessage(v);
  what += "; peripheral " + std::to_string(peripheral.confirmed.size());
  if (!peripheral.validated && !peripheral.reason.empty()) what += " (" + peripheral.reason + ")";
  what += SegmentMessage(segment, s);
  return what + (step_ == LearningStep::kDone ? "; done" : std::string(". ") + kPrompt);
}

std::string LearningSession::SegmentMessage(const SegmentOutcome& segment, const LearningSnapshot& s) {
  char text[200];
  std::string out;
  if (segment.moved && *segment.moved) {
    std::snprintf(text, sizeof text, "; the part of the segment that moved learned (%.0f %% of it changed)",
                  100 * segment.moved_share);
    out = text;
  } else if (segment.moved) {
    out = "; no segment learned: " + segment.moved_reason;
  }
  if (!segment.plain) return out;
  if (!*segment.plain) {
    std::snprintf(text, sizeof text, "; no segment (%s)", s.segment_reason.c_str());
    return out + text;
  }
  if (segment.moved) return out;  // the segment after the move is kept for the next one, not learned
  if (segment.hue_change < 0)
    std::snprintf(text, sizeof text, "; segment %s", segment.learned ? "learned" : "not learned (none before)");
  else
    std::snprintf(text, sizeof text, "; segment %s (hue %.2f from before)", segment.learned ? "learned" : "not learned",
                  segment.hue_change);
  return out + text;
}

// ---- Helpers over the devices --------------------------------------------------------------------

std::optional<LearnedView> LearningSession::SegmentView(const CameraFrames& frames, const Eigen::Vector3d& at,
                                                        const Isometry3d& object_from_world, LearningSnapshot& s,
                                                        cv::Mat* mask) const {
  if (!options_.segment_plain) return std::nullopt;
  if (!table_) {
    s.segment_reason = "no table seen: the plain object is not segmented";
    return std::nullopt;
  }
  if (!HasColourFovealPair(frames)) {
    s.segment_reason = "the foveal images are not colour images";
    return std::nullopt;
  }
  const auto t0 = SteadyClock::now();
  PlainSegment segment = SegmentPlainObject(frames, HeadStereo(head_, frames.joints, true), *table_, at,
                                            object_from_world, moves_, options_);
  if (segment.view) {
    s.segment_reason.clear();
    s.segment_outline = std::move(segment.outline);
    if (mask) *mask = segment.mask;
  } else {
    s.segment_reason = segment.reason;
  }
  s.timings.push_back({"foveal segment", MsSince(t0), false});
  return std::move(segment.view);
}

std::shared_ptr<const LearningSnapshot> LearningSession::Run() {
  if (step_ == LearningStep::kPaused) Step();  // try the interrupted step again
  while (step_ != LearningStep::kDone && step_ != LearningStep::kFailed && step_ != LearningStep::kPaused) Step();
  return Snapshot();
}

LookReport LearningSession::Look(const Eigen::Vector3d& target, LearningSnapshot& s) {
  const auto t0 = SteadyClock::now();
  LookReport look = LookAt(head_, actuator_, cameras_, target, options_.look);
  const double wall = MsSince(t0);
  s.timings.push_back({"gaze", look.gaze.ms, false});
  // The wall time of the move and the grab: the head's motion on a real head, the render on the
  // simulated one (whose reported duration is what a real head would take, not time spent here).
  s.timings.push_back({"saccade and grab", std::max(0.0, wall - look.gaze.ms), true});
  return look;
}

bool LearningSession::GrabInto(CameraFrames* frames, const char* stage, LearningSnapshot& s) {
  const auto t0 = SteadyClock::now();
  const LearningStep in = step_;
  FrameResult r = cameras_.Grab();
  s.timings.push_back({stage, MsSince(t0), true});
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
  const auto t0 = SteadyClock::now();
  const CameraId l = foveal ? CameraId::kFovealLeft : CameraId::kPeripheralLeft;
  const CameraId r = foveal ? CameraId::kFovealRight : CameraId::kPeripheralRight;
  PerceptionOptions perception = options_.perception;
  perception.matching.line_search = perception.matching.line_search || options_.stereo_line_search;
  if (foveal) perception.matching.line_search_min_zncc = options_.foveal_line_search_min_zncc;
  const StereoCloud cloud =
      ComputeStereoCloud(frames.Image(l), frames.Image(r), HeadStereo(head_, frames.joints, foveal), perception);
  FeatureCloud out = FeatureCloud::FromStereo(cloud);
  s.timings.push_back({stage, MsSince(t0), false});
  return out;
}

std::vector<int> LearningSession::FixationPoints(const FeatureCloud& cloud, const Eigen::Vector3d& at) const {
  return PointsAtFixation(cloud, at, table_, options_.perception.hypotheses.table_threshold,
                          options_.recognition_fixation_radius, options_.recognition_fixation_height);
}

std::optional<Eigen::Vector3d> LearningSession::CorrectiveTarget(const CameraFrames& frames, const Eigen::Vector3d& at,
                                                                 LearningSnapshot& s) const {
  if (!options_.segment_plain || !table_ || options_.corrective_search_radius <= options_.segment.search_radius)
    return std::nullopt;
  if (!HasColourFovealPair(frames)) return std::nullopt;
  const cv::Mat& left = frames.Image(CameraId::kFovealLeft);
  const cv::Mat& right = frames.Image(CameraId::kFovealRight);
  const auto t0 = SteadyClock::now();
  ParallaxOptions wide = options_.segment;
  wide.search_radius = options_.corrective_search_radius;
  const StereoGeometry g = HeadStereo(head_, frames.joints, true);
  const ParallaxSegment segment = SegmentAbovePlane(left, right, g, *table_, at, wide);
  s.timings.push_back({"corrective segment", MsSince(t0), false});
  const std::optional<Eigen::Vector3d> x = SegmentCentre(segment, g, table_->normal, at);
  if (!x) return std::nullopt;
  if ((*x - at).norm() > options_.corrective_max_shift) return std::nullopt;
  return x;
}

}  // namespace saccade
