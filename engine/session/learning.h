#pragma once
// The teaching procedure of the paper's section II as a state machine over the ports (frame
// source, head actuator, teacher), independent of any user interface:
//
//   kStart --Step--> kHypotheses      peripheral hypotheses; one is chosen (the largest, the one
//                                     nearest a point given by the front end, or an id)
//   kHypotheses --FindByMotion-->     (when the teacher's object has no hypothesis of its own) the
//        kHypotheses                  teacher moves it once; the largest region of the left
//                                     peripheral image that changed, placed on the table, is a new
//                                     hypothesis (with the points in it), which is chosen
//   kHypotheses --Step--> kReady      saccade to its centroid; the foveal hypothesis (the whole
//                                     foveal cloud) and the peripheral one in the new view;
//                                     the prompt asks the teacher to move the object
//   kReady --Step--> kTracked         the teacher moves it; in the same posture the peripheral
//                                     RBMF validates the hypothesis and, while the object is
//                                     still in the foveal view, the foveal RBMF finds its motion
//                                     more precisely (the object's tracking); when neither
//                                     finds it (it left the foveal view, or has few features),
//                                     the left peripheral image's change around where it stood
//                                     (engine/hypotheses/change.h) says where it went, and the
//                                     saccade goes there (the motion is then only a guess: the
//                                     foveal validation must find it); a move in which nothing
//                                     moved returns to kReady, not validated
//   kTracked --Step--> kReady|kDone   saccade to where the object went; foveal validation (RBMF,
//                                     SFF or both); the confirmed features are accumulated for
//                                     each representation (peripheral, foveal RBMF, foveal SFF)
//
// A device fault (the cameras give no frames, the head fails or is unplugged: FrameResult not ok,
// HeadMoveResult::fault) pauses the session in kPaused with the error; the next Step() tries the
// interrupted step again from where it stopped (a teacher's move already made is not asked for
// again), so the session resumes when the device is back. Any other failure (an unreachable
// object, a teacher who could not move it, no hypothesis) leaves it in kFailed with the error.
// Either way everything accumulated so far stays. Every step publishes an immutable snapshot
// that any thread may read while the next step runs.

#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/hypotheses/change.h"
#include "engine/hypotheses/parallax.h"
#include "engine/hypotheses/perception.h"
#include "engine/recognition/recognition.h"
#include "engine/session/look.h"
#include "engine/session/ports.h"
#include "engine/validation/accumulation.h"
#include "engine/validation/validation.h"

namespace saccade {

enum class LearningStep { kStart, kHypotheses, kReady, kTracked, kDone, kFailed, kPaused };
const char* StepName(LearningStep step);

/// The three representations of an object (the paper's Table I).
enum class Representation { kPeripheral = 0, kFovealRbmf = 1, kFovealSff = 2 };
constexpr int kNumRepresentations = 3;
const char* RepresentationName(Representation r);  ///< "peripheral", "foveal_rbmf", "foveal_sff"
/// The inverse of RepresentationName; nothing for any other name.
std::optional<Representation> RepresentationFromName(std::string_view name);

struct LearningOptions {
  PerceptionOptions perception;
  ValidationOptions validation;
  AccumulationOptions accumulation;
  LookOptions look;
  int pushes = 6;              ///< teacher moves in a session
  bool foveal_rbmf = true;     ///< validate in the foveal view with the rigid body motion filter
  bool foveal_sff = true;      ///< and/or with the static feature filter
  int chosen_hypothesis = -1;  ///< peripheral hypothesis to learn (-1: see `target_hint`)
  /// When no id is given: the hypothesis with the point nearest this world point (a point on or
  /// in the object: a front end sets it from a click); without it, the largest hypothesis.
  bool use_target_hint = false;
  Eigen::Vector3d target_hint = Eigen::Vector3d::Zero();
  /// Metres: when no hypothesis has a point this near the hint, the session stops and says so
  /// (the object shown has no hypothesis in the peripheral view) instead of learning another one.
  double max_hint_distance = 0.1;
  /// When the peripheral RBMF does not validate but the object's motion was found in the foveal
  /// view, the peripheral features are matched under that motion (guided matching).
  bool peripheral_under_foveal_motion = true;
  /// The peripheral RBMF's candidates per hypothesis feature (ValidationOptions::
  /// candidates_per_feature): the peripheral hypotheses have a few features only.
  int peripheral_candidates = 3;
  /// The peripheral hypothesis is carried into a new view (after a saccade: the scene did not move;
  /// after a move: by the object's motion) as the points of the new cloud within this many metres
  /// of where its points went.
  double transfer_radius = 0.015;
  /// The peripheral object features are followed into the view after a saccade by guided
  /// matching (same scene, another viewpoint: descriptors differ more than between two frames).
  GuidedMatchOptions transfer{true, 0.015, 380, 0.9};
  /// Fewer tracked object features than this in the foveal view and the RBMF hypothesis of the
  /// next move is the whole foveal cloud again (as for the first move).
  int min_tracked_features = 10;
  /// FindByMotion: what changed in the left peripheral image (the head has not moved); without a
  /// table to place it on, the changed points' centroid when there are at least `min_moved_points`.
  ChangeOptions change;
  int min_moved_points = 3;
  /// Radians: FindByMotion compares the two views only when no joint moved more than this
  /// between them (a real head's encoders jitter a little).
  double max_posture_change = 1e-3;
  /// A move whose motion neither the foveal nor the peripheral tracking found: the object is
  /// looked for where the left peripheral image changed (a region that reaches within this many
  /// pixels of where the object stood); false: the move is not validated and the head stays.
  bool find_lost_by_change = true;
  /// A move that neither view tracked nor the change placed, but whose foveal tracking found a
  /// motion that too few features follow to validate it: the head looks where that motion puts the
  /// object, and the foveal validation there decides (as after a change); false: not validated.
  bool guess_from_weak_tracking = true;
  double lost_change_margin = 20;
  /// The learned views' colour histograms: hue with 3 chroma levels, so that objects of one hue
  /// but of different vividness (a pale wooden block, a yellow sponge, a pear) differ. Photographs
  /// (ImageViewOptions) keep hue alone; views of one representation share one layout.
  HueOptions hue{.chroma_bins = 3};
  /// The initial foveal hypothesis that is recognised: the foveal points within this many metres
  /// of the peripheral hypothesis's points (the whole foveal view, as validation uses, holds the
  /// background too); when fewer than `min_tracked_features` are that near, those within
  /// `recognition_fixation_radius` of where the head looks and not on the table (at least
  /// `recognition_min_points` of them); else the whole view.
  double recognition_radius = 0.03;
  /// False: the initial foveal hypothesis recognised is the whole foveal view, background
  /// included (the paper's), and `recognition_radius`, the segment and the corrective saccade play
  /// no part in it.
  bool recognise_near_hypothesis = true;
  /// After a move whose object has fewer than `recognition_min_confirmed` confirmed features in
  /// view (no move validated yet, or a few confirmed), or whose motion was not found: the foveal
  /// points where the head looks (within `recognition_fixation_radius`, not on the table) are
  /// recognised, as the initial hypothesis is; false: the confirmed features when there are
  /// `recognition_min_points`, else no foveal answer.
  bool recognise_unconfirmed = true;
  /// Where the head looks, with a table seen: the points above the table within
  /// `recognition_fixation_radius` of the vertical line through the fixation point, up to
  /// `recognition_fixation_height` above the table (an object stands there: a bottle's upper
  /// half and a bowl's rim are far from a point at its foot); without a table, those within
  /// `recognition_fixation_radius` of the point.
  double recognition_fixation_radius = 0.08;
  double recognition_fixation_height = 0.35;
  int recognition_min_points = 3;
  /// After a move, the object's confirmed features are what is recognised when there are at least
  /// this many (and `recognition_min_points`); a move that confirmed fewer is recognised by what
  /// the head looks at, as an unconfirmed one is (`recognise_unconfirmed`): a handful of confirmed
  /// features is a poorer view of the object than the points where it stands. On the experiment's
  /// 20 YCB objects, 10 (against 3) changed 5 of the 360 foveal answers after the pushes over
  /// seeds 1-3: 4 from wrong to right, 1 from one wrong object to another.
  int recognition_min_confirmed = 10;
  /// A plain object (fewer than `min_tracked_features` of its features in a foveal view): its view
  /// is the object segmented where the head looks by plane plus parallax against the table
  /// (engine/hypotheses/parallax.h): SIFT on a grid inside the segment (every `segment_grid`
  /// pixels, `segment_patch` wide) and the segment's hue histogram. Such a view is learned after a
  /// move whose motion was found but not validated when the segment's hue histogram is within
  /// `segment_max_hue_distance` (chi-square) of the one before the move (the same object); it is
  /// what is recognised when fewer than `min_tracked_features` points stand where the head looks
  /// (and fewer than `recognition_min_points` are confirmed). False: the features alone.
  bool segment_plain = true;
  ParallaxOptions segment;
  int segment_grid = 10;
  float segment_patch = 16.0f;
  int segment_max_points = 150;  ///< a larger segment's grid is sparser (the vocabulary is shared)
  double segment_max_hue_distance = 0.35;
  /// A corrective saccade: after the saccade to a plain object's hypothesis (fewer than
  /// `min_tracked_features` points near it) when no segment stands where the head looks, the
  /// segment nearest the fixation within `corrective_search_radius` foveal pixels (instead of
  /// `segment.search_radius`) is looked at once more, where its centre's ray meets the upright
  /// plane through the fixation that faces the head. A fixation that a change placed lands a few
  /// centimetres off a small object, and every later step looks for the object where the head
  /// looks. 0 (or at most `segment.search_radius`): none.
  double corrective_search_radius = 160;
  double corrective_max_shift = 0.15;  ///< metres: a farther correction is not made
  /// Recognises the initial hypothesis and the object after every move (an answer per
  /// representation in the snapshot); none: no recognition.
  std::shared_ptr<const Recogniser> recogniser;
  void Check() const;
};

/// What a feature of a view is in the current step.
enum class FeatureState : uint8_t { kOther = 0, kHypothesis, kConfirmed, kCandidate };

/// A camera pair's point cloud as the snapshot shows it.
struct ViewState {
  std::vector<cv::Point2f> left_px;    ///< left image positions
  std::vector<Eigen::Vector3d> world;  ///< world positions
  std::vector<FeatureState> state;     ///< per point
};

struct StageTime {
  std::string name;
  double ms = 0;
  bool device = false;        ///< time spent in a device (teacher, head motion, grabbing or rendering)
  bool after_result = false;  ///< spent after the step's foveal result was in (the peripheral update)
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

/// Everything a front end shows after a step. Immutable once published.
struct LearningSnapshot {
  LearningStep step = LearningStep::kStart;
  int moves = 0;            ///< teacher moves so far
  int validated_moves = 0;  ///< of them, validated (the object's motion found and the foveal validation passed)
  int pushes = 0;           ///< moves the session will ask for
  std::string message;      ///< the prompt or what happened
  std::string error;        ///< kFailed or kPaused: why
  LearningStep paused_in = LearningStep::kStart;  ///< kPaused: the step that a Step() tries again
  CameraFrames frames;                            ///< the images of the step
  ViewState peripheral, foveal;
  std::vector<Hypothesis> hypotheses;  ///< peripheral hypotheses of the first view
  int chosen = -1;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< where the head looks (world)
  std::optional<ValidationReport> peripheral_validation, tracking, foveal_rbmf, foveal_sff;
  std::string motion_source;  ///< "foveal", "peripheral", "change" or "weak tracking": what found where the object went
  std::array<int, kNumRepresentations> accumulated{};  ///< features per representation
  /// The accumulated object as it was after the step (a copy: safe to read while the next runs).
  std::shared_ptr<const LearnedObject> object;
  /// With a recogniser: per representation, the answer for the step's view of the object (after
  /// the saccade: the initial hypotheses; after a move: the features tracked on the object).
  std::array<std::optional<RecognitionAnswer>, kNumRepresentations> recognition;
  /// Per representation: the answer after a move is of the points where the head looks, not of
  /// confirmed features (LearningOptions::recognise_unconfirmed).
  std::array<bool, kNumRepresentations> recognition_unconfirmed{};
  /// After the saccade (kReady, no move yet): the foveal points (indices into `foveal`) whose
  /// appearance is the initial hypothesis that is recognised.
  std::vector<int> recognised;
  /// The outer contour (left foveal pixels) of the plain object's segment when the step made one,
  /// and why not when it found none.
  std::vector<cv::Point2f> segment_outline;
  std::string segment_reason;
  std::vector<StageTime> timings;  ///< of the last step
  double ResultMs() const;         ///< the same, up to the foveal result (without the peripheral update after it)
};

/// The points of `cloud` where the head looks at `at`. With a table (normal up): those more than
/// `table_threshold` and at most `height` above it, within `radius` of the vertical line through
/// `at` (an object standing there); without one: those within `radius` of `at`.
std::vector<int> PointsAtFixation(const FeatureCloud& cloud, const Eigen::Vector3d& at,
                                  const std::optional<PlaneModel>& table, double table_threshold, double radius,
                                  double height);

class LearningSession {
 public:
  /// The devices must outlive the session.
  LearningSession(const Head& head, HeadActuator& actuator, FrameSource& cameras, Teacher& teacher,
                  LearningOptions options = {});

  /// Runs one step (see the table at the top) and returns its snapshot. In kDone or kFailed it
  /// does nothing; in kPaused it tries the interrupted step again (and pauses again while the
  /// device is still gone).
  std::shared_ptr<const LearningSnapshot> Step();
  /// Runs steps until kDone, kFailed or kPaused (from kPaused: tries the interrupted step first).
  std::shared_ptr<const LearningSnapshot> Run();
  /// In kHypotheses: learn this hypothesis instead (false when there is no such id).
  bool Choose(int hypothesis_id);
  /// In kHypotheses: asks the teacher to move the object meant (for one that has no hypothesis of
  /// its own: plain, small or half hidden) and finds it by what changed in the left peripheral
  /// image (engine/hypotheses/change.h): the hypotheses are formed again in the new view, and the
  /// changed region becomes one more, chosen: its centroid is where the region stands on the
  /// table, its points the new view's points in the region above the table (there may be none).
  /// This move is not one of the session's moves. False, with the reason in the snapshot's
  /// message, when nothing that moved was found (the session stays in kHypotheses, with the new
  /// view's hypotheses) or when not in kHypotheses; the session fails when the teacher or the
  /// cameras do.
  bool FindByMotion();

  /// The last published snapshot (safe from any thread).
  std::shared_ptr<const LearningSnapshot> Snapshot() const;
  LearningStep Current() const { return step_; }
  const LearnedObject& Object() const { return object_; }

 private:
  void StepStart(LearningSnapshot& s);
  void StepLook(LearningSnapshot& s);
  void StepMove(LearningSnapshot& s);
  void StepValidate(LearningSnapshot& s);
  bool StepFindByMotion(LearningSnapshot& s);
  /// A foveal tracking that found a motion (at least `min_hypothesis_support` features follow it,
  /// moving the fixation point by `min_motion` to `max_motion`) but was not validated.
  bool WeakTracking(const ValidationReport& tracking) const;
  std::optional<Eigen::Vector3d> WhereItWent(const cv::Mat& before_left, const JointState& before_joints,
                                             std::string* why) const;
  void Publish(LearningSnapshot s);
  void Fail(LearningSnapshot& s, const std::string& error);
  /// A device fault in the step `in`: kPaused, to try `in` again.
  void Pause(LearningSnapshot& s, LearningStep in, const std::string& error);
  FeatureCloud Cloud(const CameraFrames& frames, bool foveal, const char* stage, LearningSnapshot& s) const;
  /// The points of `cloud` where the head looks at `at` (see recognition_fixation_radius).
  std::vector<int> FixationPoints(const FeatureCloud& cloud, const Eigen::Vector3d& at) const;
  bool GrabInto(CameraFrames* frames, const char* stage, LearningSnapshot& s);
  /// A saccade to `target` and the grab after it, timed (the gaze solution and the wall time).
  LookReport Look(const Eigen::Vector3d& target, LearningSnapshot& s);
  ValidationOptions PeripheralValidation() const;
  /// The plain object's view where the head looks at `at` in `frames` (segment_plain), timed;
  /// nothing when there is no table or no segment (the reason in the snapshot).
  /// Where a corrective saccade looks (LearningOptions::corrective_search_radius): nothing when
  /// the plain object is segmented where the head looks, or no segment is near.
  std::optional<Eigen::Vector3d> CorrectiveTarget(const CameraFrames& frames, const Eigen::Vector3d& at,
                                                  LearningSnapshot& s) const;
  std::optional<LearnedView> SegmentView(const CameraFrames& frames, const Eigen::Vector3d& at,
                                         const Isometry3d& object_from_world, LearningSnapshot& s) const;

  const Head& head_;
  HeadActuator& actuator_;
  FrameSource& cameras_;
  Teacher& teacher_;
  LearningOptions options_;
  LearningStep step_ = LearningStep::kStart;
  LearningStep paused_in_ = LearningStep::kStart;  // kPaused: the step to try again
  bool teacher_moved_ = false;                     // kReady: the move was made, the grab after it failed
  bool paused_in_find_ = false;                    // kPaused by FindByMotion: a grab, then kHypotheses
  LearnedObject object_;
  int moves_ = 0, validated_moves_ = 0;

  // State between steps.
  CameraFrames frames_;            // the last grab
  FeatureCloud start_peripheral_;  // the first view, before the saccade
  std::vector<Hypothesis> hypotheses_;
  int chosen_ = -1;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  FeatureCloud peripheral_before_, foveal_before_;  // in the posture of the move, before it
  std::vector<int> peripheral_hypothesis_, foveal_hypothesis_;
  Isometry3d world_from_fovea_before_ = Isometry3d::Identity();
  CameraFrames moved_frames_;      // the grab right after the move (same posture)
  FeatureCloud peripheral_after_;  // its peripheral cloud
  bool peripheral_after_computed_ = false;
  Isometry3d motion_ = Isometry3d::Identity();  // the object's motion found in kTracked
  std::vector<int> foveal_candidates_;          // RBMF candidates, in the current foveal cloud
  std::optional<ValidationReport> peripheral_report_, tracking_report_;
  std::string motion_source_;
  std::optional<PlaneModel> table_;  // the table seen in the last peripheral perception (world)
  std::vector<float> segment_hue_;   // the plain object's segment before the move (empty: none)

  mutable std::mutex mutex_;
  std::shared_ptr<const LearningSnapshot> snapshot_;
};

}  // namespace saccade
