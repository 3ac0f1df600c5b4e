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
//   kReady --Step--> kTracked         the teacher moves it; in the same posture the motion search
//                                     (engine/session/motion.h) tries its strategies in order: the
//                                     foveal RBMF of the object's features (while it is still in
//                                     the foveal view), the peripheral RBMF of the peripheral
//                                     hypothesis (the paper's tracking), where the left peripheral
//                                     image changed, a foveal motion too few features follow; the
//                                     last two only say where it went (the foveal validation there
//                                     must find the motion); a move that none finds returns to
//                                     kReady, not validated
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
// that any thread may read while the next step runs. The stages each step sequences, and the
// state they hand on, are described in docs/architecture.md ("The session's stages").

#include <array>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/hypotheses/change.h"
#include "engine/hypotheses/moved_segment.h"
#include "engine/hypotheses/parallax.h"
#include "engine/hypotheses/perception.h"
#include "engine/recognition/recognition.h"
#include "engine/session/learned_object.h"
#include "engine/session/look.h"
#include "engine/session/motion.h"
#include "engine/session/point_sets.h"
#include "engine/session/ports.h"
#include "engine/session/stage_time.h"
#include "engine/session/subject.h"
#include "engine/util/option_fields.h"
#include "engine/validation/accumulation.h"
#include "engine/validation/image_tracking.h"
#include "engine/validation/validation.h"

namespace saccade {

enum class LearningStep { kStart, kHypotheses, kReady, kTracked, kDone, kFailed, kPaused };
const char* StepName(LearningStep step);

/// The grid of SIFT features that describes a segment (a plain object has too few interest points):
/// a point every `step` pixels inside it, each `patch` pixels wide; a larger segment's grid is
/// sparser, at most about `max_points` points (the vocabulary is shared with the features).
struct SegmentGrid {
  int step = 10;
  float patch = 16.0f;
  int max_points = 150;
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("step", o.step, Range{1, 1000}, "pixels between the segment's grid points");
    v.Field("patch", o.patch, Range{1.000001, 1000}, "pixels: a grid point's SIFT patch");
    v.Field("max_points", o.max_points, Range{1, kAnyCount}, "grid points of a large segment, about");
  }
  void Check() const;
};

struct LearningOptions {
  PerceptionOptions perception;
  /// The clouds that follow the object (at the saccade to it, after every move) look along the
  /// epipolar line for the left points that no right interest point matches
  /// (StereoMatchOptions::line_search). The detectors find an object's point in both images of a
  /// pair about half the time; against the simulator's ground truth the search raises the object's
  /// left points that get a correct stereo point from 27 % to 43 % of those both cameras see in the
  /// periphery (tests/devices/perception_sim_test.cpp; 98.5 % of the points it adds are correct)
  /// and from 30 % to 51 % in the fovea (at `foveal_line_search_min_zncc`), and the features the
  /// moves confirm keep their precision.
  /// The peripheral hypotheses are fitted to the interest points' matches alone: with the search's
  /// points too, smooth objects (the fruit) get hypotheses whose moves confirm features at 84 %
  /// precision, and the other objects' moves at 98.7 %.
  bool stereo_line_search = true;
  /// The fovea's line search: smallest correlation. Its wrong matches are few (against ground
  /// truth, of the object points it adds 99.7 % correct at 0.95 and 99.8 % at 0.8); what took the
  /// RBMF's confirmed features below 99 % precision at lower correlations was the table points it
  /// adds where the object stands on it, which `foveal_off_table` keeps out.
  double foveal_line_search_min_zncc = 0.85;
  /// The foveal filters confirm no feature on the table: where an object stands on the table its
  /// outline meets the table's texture, and a corner there looks like the object's edge, so it
  /// moves with the object from view to view, but it is a point of the table (against ground truth,
  /// four in five of the foveal filters' wrong features lie within 1 mm of the table). The table is
  /// the peripheral view's, placed by the foveal points within `table_threshold` of it
  /// (PlaneInCloud); a feature within `foveal_table_band` of it is not the object's.
  bool foveal_off_table = true;
  double foveal_table_band = 0.002;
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
  /// When the object's motion was found in the foveal view, the peripheral features are matched
  /// under that motion (guided matching) where the peripheral RBMF does not validate, or validates
  /// with fewer features than the foveal filters need (`validation.min_confirmed`): a motion fitted
  /// to 4 or 5 peripheral points is what the peripheral view has alone, but the fovea's is
  /// validated by many more, to a few millimetres.
  bool peripheral_under_foveal_motion = true;
  /// Under the foveal motion the peripheral features are matched within `radius` of where it puts
  /// them, and that is also the residual they may keep; `peripheral_under_motion_min_features` of
  /// them that follow it validate the peripheral view. The motion is the fovea's, known to a few
  /// millimetres and validated by its own features, so each peripheral feature is tested against it
  /// alone rather than voting for a motion; the gate is the peripheral depth's precision (about
  /// 1.2 cm at a metre).
  GuidedMatchOptions peripheral_under_motion{true, 0.012, 380, 0.9};
  int peripheral_under_motion_min_features = 1;
  /// The foveal filters match the features again under the object's motion (guided matching,
  /// ValidationOptions::guided): the RBMF under the motion it found, then refines the motion on
  /// them; the SFF under the motion of the features that moved, and confirms those found there that
  /// moved too. Each feature is looked for only within `radius` of where the motion puts it, so a
  /// looser descriptor test than the global matching's finds the features that lost its ratio test
  /// to look-alikes elsewhere in the view (a box's repeated print, the table's grain). The gate is
  /// the foveal depth's precision, a few millimetres: a wider one holds more neighbours, against
  /// which the ratio test refuses more. Off: the descriptor matches alone (the paper's).
  GuidedMatchOptions foveal_guided{true, 0.004, 350, 0.9};
  /// Once the foveal RBMF has found the object's motion, the features of its hypothesis that no
  /// match found are looked for in the foveal images where the motion puts them (their patches
  /// from before the move, warped by the motion; engine/validation/image_tracking.h), and each
  /// one found there is confirmed by the move. Off: a feature is confirmed only when the interest
  /// point detector finds it again (the paper's).
  ImageTrackingOptions foveal_image_tracking;
  /// The same in the peripheral view once its RBMF is validated (by itself or under the foveal
  /// motion), with the gate of its depth's precision at a metre. A peripheral patch spans four
  /// times the foveal one on the object, its rim and the background behind it included, so the
  /// object's own points correlate less after a move; the depth gate is what refuses the others
  /// (against ground truth, 0.92 to 0.75 kept the precision at 99.7 % while the recall rose).
  ImageTrackingOptions peripheral_image_tracking{.min_zncc = 0.8, .radius = 0.006};
  /// The peripheral RBMF's candidates per hypothesis feature (ValidationOptions::
  /// candidates_per_feature): the peripheral hypotheses have a few features only.
  int peripheral_candidates = 3;
  /// The peripheral RBMF validates a move that at least this many features follow, hypothesis and
  /// candidates together (ValidationOptions::min_confirmed; at least `validation.
  /// min_hypothesis_support` of them the hypothesis's). A peripheral hypothesis holds about 11
  /// features at a metre, of which 7 are found again within a centimetre after a push: the
  /// foveal views' 6 refuses most moves. Against ground truth (each object's first hypothesis in 40 random
  /// scenes, one push each; tests/devices/validation_sim_test.cpp), 4 validates 65 % of the pushes,
  /// every motion within 3 cm of the true one, 99.6 % of the confirmed features on the object, and
  /// no scene in which nothing moved. Three pairs always fit a rigid motion: the fourth is the
  /// one that verifies it.
  int peripheral_min_confirmed = 4;
  /// The peripheral hypothesis is carried into a new view (after a saccade: the scene did not move;
  /// after a move: by the object's motion) as the points of the new cloud within this many metres
  /// of where its points went.
  double transfer_radius = 0.015;
  /// The peripheral object features are followed into the view after a saccade by guided
  /// matching (same scene, another viewpoint: descriptors differ more than between two frames).
  GuidedMatchOptions transfer{true, 0.015, 380, 0.9};
  /// The object's features are followed from view to view as a model, not only as the matches of
  /// the last move: after every view whose object pose is known (a move whose motion was found,
  /// the saccade after it), each feature of the representation that no point of the new view
  /// carries is looked for where the pose puts it (AccumulatedObject::Reacquire). A feature that
  /// the ratio test or a saccade lost, or that left the view and came back, is the object's again,
  /// and the next move's hypothesis holds it. The foveal depth is precise to a few millimetres, and
  /// a found feature joins the next RBMF hypothesis: the gate is 5 mm, the descriptor as near as
  /// the accumulation's "same feature" (AccumulationOptions::merge_descriptor_distance) and the
  /// ratio the matching's: with a wider gate (8 mm, 300, 0.9) the robot's estimate of where the
  /// object is drifted in the soak's scene of built-in boxes until no move validated. The
  /// peripheral depth is precise to about 1.5 cm, as the transfer's.
  GuidedMatchOptions foveal_reacquire{true, 0.005, 250, 0.8};
  GuidedMatchOptions peripheral_reacquire{true, 0.015, 380, 0.9};
  /// Fewer tracked object features than this in the foveal view and the RBMF hypothesis of the
  /// next move is the whole foveal cloud again (as for the first move).
  int min_tracked_features = 10;
  /// Every move's foveal RBMF hypothesis is the whole foveal view, as the first move's (the paper
  /// assumes all foveal points are the object's, and after each saccade the head fixates the
  /// object again). False: the object's tracked features and the last move's candidates (the
  /// paper's peripheral procedure), which the first move cannot give candidates to: nothing new
  /// joins the object at the second move.
  bool foveal_whole_view_hypothesis = true;
  /// At each move whose motion is known, the peripheral hypothesis also holds the peripheral
  /// points within `transfer_radius` of the object's foveal features (precise to millimetres, and
  /// many more): those before the move, matched under the foveal motion, and those after the
  /// saccade, for the next move. The peripheral tracking is seeded again by the fovea when its own
  /// hypothesis was small or lost (a move the peripheral view did not follow leaves it empty, and
  /// it would stay empty).
  bool peripheral_near_foveal = true;
  /// FindByMotion: what changed in the left peripheral image (the head has not moved); without a
  /// table to place it on, the changed points' centroid when there are at least `min_moved_points`.
  ChangeOptions change;
  int min_moved_points = 3;
  /// FindByMotion: the object stands where the change shows something above the table that was
  /// the table before (ArrivedPart, by plane plus parallax in both peripheral views, `show_parallax`),
  /// not in the whole change, which also covers the place it left: the teacher may move it by up
  /// to `TeacherOptions::show_max_shift`, and the centre of the two places is on neither.
  /// There it stands at the median of the peripheral points above the table, when they are at
  /// least `show_min_points`: the lowest changed pixel is not the object's foot when a neighbour
  /// in front hides it, and the table ray through a higher one lands behind the object.
  bool show_where_it_arrived = true;
  int show_min_points = 5;
  /// With `show_where_it_arrived`: the shown object's hypothesis is the points above the table in
  /// the arrived part and in the changed regions that part overlaps (ChangeAround), within
  /// `show_parallax.object_radius` of the vertical where it stands; not the arrived part's alone,
  /// which misses the object where it overlaps the place it left (that showed no table before).
  bool show_points_around = true;
  ParallaxOptions show_parallax;
  /// Radians: FindByMotion, and a plain object's segment with the view after the move
  /// (segment_by_motion), compare two views only when no joint moved more than this between them
  /// (a real head's encoders jitter a little).
  double max_posture_change = 1e-3;
  /// How the object's motion after a move is found, tried in this order (engine/session/motion.h):
  /// the foveal and the peripheral tracking (the paper's), then where the left peripheral image
  /// changed (a region within `lost_change_margin` pixels of where the object stood), then a
  /// foveal motion too few features follow to validate it. The last two only say where the object
  /// went: the head looks there and the foveal validation decides. A move none finds is not
  /// validated and the head stays.
  std::vector<MotionSource> motion_strategies = DefaultMotionStrategies();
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
  /// After a move, what is recognised is the object as the session's validated moves accumulated
  /// it (every feature they confirmed, the mean hue of their views), as the paper's recognition
  /// does ("accumulating the verified feature points for learning or recognition"): a move that is
  /// not validated then keeps the answer of those before it. With fewer than
  /// `recognition_min_confirmed` accumulated features (foveal) or `recognition_min_points`
  /// (peripheral), the choice above. False: the features tracked in the view after the move.
  bool recognise_accumulated = true;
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
  /// (engine/hypotheses/parallax.h): SIFT on a grid inside the segment (`segment_grid`) and the
  /// segment's hue histogram. Such a view is learned after a move whose motion was found but not
  /// validated, as `segment_by_motion` says; it is what is recognised when fewer than
  /// `min_tracked_features` points stand where the head looks and nothing of the object is
  /// accumulated. False: the features alone.
  bool segment_plain = true;
  ParallaxOptions segment;
  SegmentGrid segment_grid;
  double segment_max_hue_distance = 0.35;
  /// A plain object's view is confirmed by the move, as the static feature filter confirms
  /// features: the part of its segment before the move (the segment where the head looked) whose
  /// pixels changed while the head stood still, completed by colour (engine/hypotheses/moved_segment.h),
  /// is the view learned; the segment after the move is confirmed by the next one. After a move the
  /// plain object's moved segments so far, together, are what is recognised (when there are no
  /// accumulated features to recognise). A neighbour that the segment joined does not move and stays
  /// out of the view. False: the segment after the move, learned when its hue is within
  /// `segment_max_hue_distance` of the one before, and recognised alone.
  bool segment_by_motion = true;
  MovedSegmentOptions moved_segment;
  /// With `segment_by_motion`, every object is described both ways, not only the plain ones: the
  /// segment where the head looks is made at every view, after the step's foveal result (the
  /// teacher does not wait on it), so that every move also learns the part of it that moved, a
  /// validated move as well. After a move, the object's accumulated features and its moved
  /// segments, the move's own included (with a recogniser it is made before the answer), are both
  /// recognised and the nearer answer is given. An object of few features is
  /// validated by them in some sessions and not in others (the sponge, the pear): a view of one
  /// kind is then compared with the other's views of the same kind. False: a move learns the moved
  /// part only when its features left the object plain, and the accumulated features, when there
  /// are enough, are what is recognised.
  bool segment_every_view = true;
  /// With `segment_by_motion`, the part of the foveal segment that a move moved is the object's
  /// peripheral view too: its outline carried into the left peripheral image of the same posture
  /// across the upright plane through the fixation (where its grid points are placed), SIFT on a
  /// grid inside it and its hue. A plain object has next to no peripheral interest points at a
  /// metre, so that its peripheral view has nothing else to answer from after a move; its
  /// peripheral moved segments are recognised as the foveal ones are (when nothing is accumulated, or with
  /// `segment_every_view` the nearer of the two answers). The periphery sees the object at about a
  /// third of the fovea's scale: a finer grid of smaller patches. False: the peripheral view has
  /// the features alone.
  bool peripheral_segments = true;
  SegmentGrid peripheral_segment_grid{.step = 4, .patch = 8.0f, .max_points = 80};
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
  /// Every field, once: its name, valid range and meaning (engine/util/option_fields.h); the
  /// comments above say why each is what it is.
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Group("perception", o.perception);
    v.Field("stereo_line_search", o.stereo_line_search,
            "the clouds that follow the object look along the epipolar line for unmatched left points");
    v.Field("foveal_off_table", o.foveal_off_table, "the foveal filters confirm no feature on the table");
    v.Field("foveal_table_band", o.foveal_table_band, Range::Above(0),
            "metres from the table within which a foveal feature is the table's");
    v.Field("foveal_line_search_min_zncc", o.foveal_line_search_min_zncc, Range{-1, 1},
            "the foveal clouds' line search: smallest peak correlation");
    v.Group("validation", o.validation);
    v.Group("accumulation", o.accumulation);
    v.Group("look", o.look);
    v.Field("pushes", o.pushes, Range{1, 1000}, "teacher moves in a session");
    v.Field("foveal_rbmf", o.foveal_rbmf, "validate in the foveal view with the rigid body motion filter");
    v.Field("foveal_sff", o.foveal_sff, "validate in the foveal view with the static feature filter");
    v.Field("chosen_hypothesis", o.chosen_hypothesis, Range{-1, kAnyCount},
            "the peripheral hypothesis to learn (-1: chosen)");
    v.Field("use_target_hint", o.use_target_hint, "choose the hypothesis nearest target_hint");
    v.Field("target_hint", o.target_hint, "world point on or in the object shown");
    v.Field("max_hint_distance", o.max_hint_distance, Range{1e-6, 10}, "metres from the hint of the hypothesis chosen");
    v.Field("peripheral_under_foveal_motion", o.peripheral_under_foveal_motion,
            "peripheral features matched under the foveal motion when the peripheral RBMF fails");
    v.Group("peripheral_under_motion", o.peripheral_under_motion);
    v.Field("peripheral_under_motion_min_features", o.peripheral_under_motion_min_features, Range{1, kAnyCount},
            "peripheral features following the foveal motion that validate the peripheral view");
    v.Group("foveal_guided", o.foveal_guided);
    v.Group("foveal_image_tracking", o.foveal_image_tracking);
    v.Group("peripheral_image_tracking", o.peripheral_image_tracking);
    v.Field("peripheral_candidates", o.peripheral_candidates, Range{1, 1000},
            "the peripheral RBMF's candidates per hypothesis feature");
    v.Field("peripheral_min_confirmed", o.peripheral_min_confirmed, Range::AtLeast(1),
            "features following the peripheral RBMF's motion that validate the move");
    v.Field("transfer_radius", o.transfer_radius, Range{1e-6, 1}, "metres: the hypothesis carried into a new view");
    v.Group("transfer", o.transfer);
    v.Group("foveal_reacquire", o.foveal_reacquire);
    v.Group("peripheral_reacquire", o.peripheral_reacquire);
    v.Field("min_tracked_features", o.min_tracked_features, Range{1, kAnyCount},
            "fewer tracked features and the next RBMF hypothesis is the whole foveal view");
    v.Field("foveal_whole_view_hypothesis", o.foveal_whole_view_hypothesis,
            "every move's foveal RBMF hypothesis is the whole foveal view");
    v.Field("peripheral_near_foveal", o.peripheral_near_foveal,
            "the peripheral hypothesis holds the peripheral points near the object's foveal features");
    v.Group("change", o.change);
    v.Field("show_where_it_arrived", o.show_where_it_arrived,
            "a shown object stands where the change shows something above the table that was the table before");
    v.Field("show_min_points", o.show_min_points, Range::AtLeast(1),
            "peripheral points where a shown object arrived that place it at their median");
    v.Field("show_points_around", o.show_points_around,
            "a shown object's hypothesis is the changed points above the table around where it arrived");
    v.Group("show_parallax", o.show_parallax);
    v.Field("min_moved_points", o.min_moved_points, Range{1, kAnyCount}, "points that place a change without a table");
    v.Field("max_posture_change", o.max_posture_change, Range{0, 3.2}, "radians: views compared for a change");
    v.Field("motion_strategies", o.motion_strategies, "how the object's motion is found, in order");
    v.Field("lost_change_margin", o.lost_change_margin, Range{0, 1e4},
            "pixels: a change this near where the object stood");
    v.Group("hue", o.hue);
    v.Field("recognition_radius", o.recognition_radius, Range{1e-6, 1},
            "metres: the initial foveal hypothesis near the peripheral one");
    v.Field("recognise_near_hypothesis", o.recognise_near_hypothesis,
            "the initial foveal hypothesis is near the peripheral one (false: the whole view)");
    v.Field("recognise_unconfirmed", o.recognise_unconfirmed,
            "after a move with few confirmed features, recognise what the head looks at");
    v.Field("recognise_accumulated", o.recognise_accumulated,
            "after a move, recognise every feature the validated moves confirmed (false: the view's)");
    v.Field("recognition_fixation_radius", o.recognition_fixation_radius, Range{1e-6, 1},
            "metres around the fixation of what the head looks at");
    v.Field("recognition_fixation_height", o.recognition_fixation_height, Range{1e-6, 10},
            "metres above the table of what the head looks at");
    v.Field("recognition_min_points", o.recognition_min_points, Range{1, kAnyCount}, "fewer points are no view");
    v.Field("recognition_min_confirmed", o.recognition_min_confirmed, Range{0, kAnyCount},
            "fewer confirmed features are recognised by what the head looks at");
    v.Field("segment_plain", o.segment_plain, "segment a plain object by plane plus parallax");
    v.Group("segment", o.segment);
    v.Group("segment_grid", o.segment_grid);
    v.Field("segment_max_hue_distance", o.segment_max_hue_distance, Range{0, 1},
            "chi-square of the segment's hue to the one before the move");
    v.Field("segment_by_motion", o.segment_by_motion,
            "a plain object's view is the part of its segment that moved with the teacher's move");
    v.Group("moved_segment", o.moved_segment);
    v.Field("segment_every_view", o.segment_every_view,
            "every view's segment is made after the result: every move learns its moved part, recognised beside the "
            "accumulated features");
    v.Field("peripheral_segments", o.peripheral_segments,
            "the part of the foveal segment that moved is also the object's peripheral view");
    v.Group("peripheral_segment_grid", o.peripheral_segment_grid);
    v.Field("corrective_search_radius", o.corrective_search_radius, Range{0, 1e4},
            "foveal pixels of the corrective saccade's search (0: none)");
    v.Field("corrective_max_shift", o.corrective_max_shift, Range{1e-6, 10},
            "metres: a farther correction is not made");
    v.Input("recogniser", o.recogniser);
  }
  void Check() const;
};

/// The peripheral RBMF's options: the validation's, with the peripheral hypotheses' candidates per
/// feature and least support.
ValidationOptions PeripheralRbmfOptions(const LearningOptions& options);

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
  MotionSource motion_source = MotionSource::kNone;    ///< what found where the object went (after a move)
  std::array<int, kNumRepresentations> accumulated{};  ///< features per representation
  /// The accumulated object as it was after the step (a copy: safe to read while the next runs).
  std::shared_ptr<const LearnedObject> object;
  /// With a recogniser: per representation, the answer for the step's view of the object (after
  /// the saccade: the initial hypotheses; after a move: the features tracked on the object).
  std::array<std::optional<RecognitionAnswer>, kNumRepresentations> recognition;
  /// Per representation: what the answer is of (after a move, IsUnconfirmed: of what the head
  /// looks at, not of confirmed features; LearningOptions::recognise_unconfirmed).
  std::array<RecognisedFrom, kNumRepresentations> recognised_from{};
  /// After a move, the answer of `r` is of what the head looks at, not of confirmed features.
  bool Unconfirmed(Representation r) const {
    return moves > 0 && IsUnconfirmed(recognised_from[static_cast<size_t>(r)]);
  }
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
  /// Called (on the thread that runs the step) with a snapshot of the move's foveal result as soon
  /// as it is in, before the peripheral update and the segments that follow it in the same step
  /// (the snapshot's step is still kTracked; its message says what the fovea found): a window
  /// shows the teacher the verdict without waiting for that work. Step() returns the whole step's
  /// snapshot as before.
  using ResultListener = std::function<void(std::shared_ptr<const LearningSnapshot>)>;
  void OnFovealResult(ResultListener listener) { on_foveal_result_ = std::move(listener); }
  LearningStep Current() const { return step_; }
  const LearnedObject& Object() const { return object_; }

 private:
  /// Where a paused session resumes.
  enum class Resume {
    kStep,           ///< the step it paused in, from its start
    kGrabAfterMove,  ///< kReady: the teacher moved the object, the grab after it failed
    kGrabAfterShow   ///< FindByMotion: the grab after the teacher showed the object failed
  };

  /// The object in the posture of the next move, before it: what the move is compared with.
  struct BeforeMove {
    FeatureCloud peripheral, foveal;
    std::vector<int> peripheral_hypothesis, foveal_hypothesis;
    StereoGeometry fovea;  ///< the foveal pair where it was (the left camera's pose in the world included)
    /// The plain object's segment there (segment_by_motion): its mask in the left foveal image,
    /// the image and the posture it was seen in, and the left peripheral image of that posture.
    struct Segment {
      cv::Mat mask, image, peripheral_image;
      JointState joints{};
    };
    std::optional<Segment> segment;
  };

  /// The move found, until the saccade that follows it.
  struct AfterMove {
    CameraFrames frames;                     ///< the grab right after the move (same posture)
    std::optional<FeatureCloud> peripheral;  ///< its peripheral cloud, when the search made it
    MotionEstimate motion;
    std::optional<ValidationReport> tracking, peripheral_tracking;
  };

  /// The foveal validation after the saccade to the moved object.
  struct FovealValidation {
    std::optional<ValidationReport> rbmf, sff;
    Isometry3d motion = Isometry3d::Identity();  ///< the object's motion: the RBMF's, else the search's
    bool where_only = false;                     ///< the motion only says where the object went
    bool Validated() const { return (!rbmf || rbmf->validated) && (!sff || sff->validated); }
    /// Each filter's report (empty when the filter is off) with its representation.
    std::array<std::pair<const std::optional<ValidationReport>*, Representation>, 2> Reports() const {
      return {{{&rbmf, Representation::kFovealRbmf}, {&sff, Representation::kFovealSff}}};
    }
  };

  /// The plain object's segment at the moved object, and whether it was learned (for the message).
  struct SegmentOutcome {
    std::optional<std::optional<LearnedView>> plain;  ///< made at all; found
    double hue_change = -1;                           ///< against the one before the move
    bool learned = false;
    /// segment_by_motion: the part of the segment before the move that moved (made at all).
    std::optional<std::optional<LearnedView>> moved;
    double moved_share = 0;    ///< of the segment before the move, the share that changed
    std::string moved_reason;  ///< why no part of it moved
    /// Per representation: the moved part was learned as its view.
    std::array<bool, kNumRepresentations> moved_learned{};
    /// The moved part was made to stand beside the features (MovedPartBesideFeatures), found or not.
    bool moved_beside_features = false;
    cv::Mat plain_mask;  ///< the segment after the move's mask, when it was found
    cv::Mat moved_mask;  ///< the moved part's mask (left foveal image before the move), when found
    /// peripheral_segments: the moved part's peripheral view (made at all; found).
    std::optional<std::optional<LearnedView>> peripheral_moved;
  };

  // The steps (the table at the top) and the stages they sequence.
  void StepStart(LearningSnapshot& s);
  void StepLook(LearningSnapshot& s);
  void StepMove(LearningSnapshot& s);
  void StepValidate(LearningSnapshot& s);
  bool StepFindByMotion(LearningSnapshot& s);
  std::vector<int> PointsAboveTable(const FeatureCloud& cloud, const cv::Mat& mask, const SupportPlane& table) const;
  bool ShownNothing(const ChangedRegion& region, const std::vector<int>& moved_points, LearningSnapshot& s);
  /// Where the shown object arrived among the `changed` pixels (ArrivedPart); nothing when
  /// nothing changed (`change`, their largest region, not found), or it is not found, or
  /// `show_where_it_arrived` is off, or no table was seen.
  std::optional<ChangedRegion> WhereItArrived(const ChangedRegion& change, const cv::Mat& changed,
                                              const CameraFrames& before, const StereoGeometry& peripheral,
                                              const SupportPlane& table) const;
  const Hypothesis* ChooseHypothesis(LearningSnapshot& s);
  const Hypothesis* NearestToHint(LearningSnapshot& s);
  bool LookAtHypothesis(const Hypothesis& chosen, LearningSnapshot& s);
  RecognitionSubject ChooseInitialSubject(const Hypothesis& chosen, std::optional<LearnedView>* plain,
                                          std::string* correction, LearningSnapshot& s);
  void RecogniseInitial(const RecognitionSubject& foveal, LearningSnapshot& s) const;
  bool AskTheTeacher(LearningSnapshot& s);
  void MoveNotFollowed(MoveEvidence& evidence, const std::string& why_not, LearningSnapshot& s);
  /// The features of the foveal RBMF's hypothesis that it did not confirm, looked for in the
  /// images after the move (LearningOptions::foveal_image_tracking): those found join `after` and
  /// the report's confirmed features.
  void FindAgainInFovea(ValidationReport& rbmf, FeatureCloud& after, const StereoGeometry& fovea,
                        LearningSnapshot& s) const;
  /// The other way (ImageTrackingOptions::backward): the unconfirmed points near the object after
  /// the move, looked for in the foveal images before it; those found join the foveal cloud before
  /// the move and the report's confirmed features.
  void FindBeforeInFovea(ValidationReport& rbmf, const FeatureCloud& after, const StereoGeometry& fovea,
                         LearningSnapshot& s);
  /// The foveal RBMF and SFF of the move; `fovea` is the foveal pair after the saccade to the
  /// moved object.
  FovealValidation ValidateFoveal(FeatureCloud& after, const StereoGeometry& fovea, LearningSnapshot& s);
  /// The table in a foveal cloud (PlaneInCloud of the peripheral one); nothing when
  /// `foveal_off_table` is off or no table was seen.
  std::optional<PlaneModel> FovealTable(const FeatureCloud& cloud) const;
  SegmentOutcome AccumulateFoveal(const FovealValidation& v, const FeatureCloud& after, const Eigen::Vector3d& target,
                                  const Isometry3d& object_from_world_before, LearningSnapshot& s);
  void LearnSegment(Representation r, const LearnedView& plain, SegmentOutcome* segment);
  /// segment_by_motion: the view of the part of the segment before the move that moved, seen in
  /// the grab right after the move (nothing, with the reason in `segment`, when none did).
  std::optional<LearnedView> MovedSegmentView(const Isometry3d& object_from_world_before,
                                              SegmentOutcome* segment) const;
  /// The plain object's segment in the current view becomes the one the next move is compared with.
  void KeepSegment(const std::optional<LearnedView>& view, const cv::Mat& mask);
  /// segment_every_view, after the step's foveal result: the part of the segment before the move
  /// that moved, learned in each foveal representation that did not learn it already (a validated
  /// move's, or one whose features were carried).
  void LearnMovedPartBesideFeatures(const FovealValidation& v, const Isometry3d& object_from_world_before,
                                    SegmentOutcome* segment, LearningSnapshot& s);
  /// segment_every_view: the part of the segment before the move that moved, beside the move's
  /// confirmed features; made once per move (timed as after the result or not), kept in `segment`
  /// when found, without a reason for the message when not. Null when none moved.
  const LearnedView* MovedPartBesideFeatures(const Isometry3d& object_from_world_before, SegmentOutcome* segment,
                                             bool after_result, LearningSnapshot& s) const;
  /// The segment where the head looks at `at` now becomes the one the next move is compared with:
  /// the plain object's found in the step, else (segment_every_view, after the result, when a move
  /// follows) made now, when it holds most of `object_points` of `cloud` (the object's points in
  /// the current foveal view); none otherwise.
  void KeepNextSegment(const Eigen::Vector3d& at, const SegmentOutcome& segment, const FeatureCloud& cloud,
                       const std::vector<int>& object_points, LearningSnapshot& s);
  /// Whether `mask` (of the left foveal image) holds at least half of `points` of `cloud`; true
  /// when there are too few points to tell.
  static bool HoldsMostOf(const cv::Mat& mask, const FeatureCloud& cloud, const std::vector<int>& points);
  static constexpr int kMinPointsToCheckASegment = 3;
  void NextFovealHypothesis(const FovealValidation& v, const FeatureCloud& after,
                            const std::function<const std::vector<FeatureMatch>&()>& carried);
  /// The peripheral tracking of the move; `foveal_object_before` are the object's points in the
  /// foveal view before it (FovealObjectPointsBefore).
  /// `segment` is the move's (its moved part is recognised in the peripheral view too when the
  /// foveal step made it).
  const ValidationReport& UpdatePeripheral(const FovealValidation& v, const std::vector<int>& foveal_object_before,
                                           const Isometry3d& object_from_world_before, SegmentOutcome* segment,
                                           LearningSnapshot& s);
  /// peripheral_segments: the peripheral view of the part of the foveal segment that the move
  /// moved, made once per move (null when no part moved or it holds too few grid points).
  const LearnedView* PeripheralMovedSegment(const Isometry3d& object_from_world_before, SegmentOutcome* segment,
                                            LearningSnapshot& s) const;
  /// peripheral_segments, after the result: the moved part's peripheral view is learned when a
  /// foveal representation learned the moved part.
  void LearnPeripheralMovedSegment(const Isometry3d& object_from_world_before, SegmentOutcome* segment,
                                   LearningSnapshot& s);
  /// After the saccade: the peripheral view of the new posture, the object's features and its
  /// hypothesis carried into it; `foveal` is the foveal view of that posture.
  void TransferPeripheral(bool pose_known, const FeatureCloud& foveal, LearningSnapshot& s);
  /// The object's features tracked in the current foveal view (indices into it).
  std::vector<int> FovealObjectPoints() const;
  /// Before the accumulation of the move: the object's points in the foveal view before it.
  std::vector<int> FovealObjectPointsBefore(const FovealValidation& v) const;
  /// The points of `peripheral` within `transfer_radius` of `foveal_points` of `foveal` (the two
  /// views of one posture): the object's peripheral points by what the fovea knows of it.
  std::vector<int> PeripheralNearFoveal(const FeatureCloud& peripheral, const FeatureCloud& foveal,
                                        const std::vector<int>& foveal_points) const;
  std::string ValidationMessage(const FovealValidation& v, const ValidationReport& peripheral,
                                const SegmentOutcome& segment, const LearningSnapshot& s) const;
  /// Whether the move was validated, why a foveal filter refused it, and what each confirmed.
  std::string FovealMessage(const FovealValidation& v) const;
  /// The step's snapshot `s` so far, which holds the move's foveal result, to the listener
  /// (OnFovealResult), when there is one.
  void PublishFovealResult(const FovealValidation& v, const LearningSnapshot& s);
  /// What the move did with the plain object's segment, for the message ("" when it made none).
  static std::string SegmentMessage(const SegmentOutcome& segment, const LearningSnapshot& s);

  /// Answers `subject` for representation `r` (of `cloud`, whose left image is `bgr`).
  void Recognise(Representation r, const RecognitionSubject& subject, const FeatureCloud& cloud, const cv::Mat& bgr,
                 LearningSnapshot& s) const;
  RecognitionAnswer Answer(Representation r, const RecognitionSubject& subject, const FeatureCloud& cloud,
                           const cv::Mat& bgr) const;
  /// The answer after a move in representation `r`: AfterMoveSubject's; with
  /// segment_every_view, when it is of the accumulated features and the object has moved
  /// segments too, the nearer of the two answers. `pending` and `pending_segment`: this move's
  /// validated view and the part of its segment that it moved, not yet stored (may be null).
  void RecogniseAfterMove(Representation r, const LearnedView* pending, const LearnedView* pending_segment,
                          const std::function<RecognitionSubject()>& otherwise, const FeatureCloud& cloud,
                          const cv::Mat& bgr, LearningSnapshot& s) const;
  SubjectOptions Subject() const;
  /// The object as its validated moves accumulated it in representation `r`, `pending` (this
  /// move's validated view, not yet stored) included; nothing without recognise_accumulated or
  /// with fewer features than `min_features`.
  std::optional<LearnedView> AccumulatedSubject(Representation r, const LearnedView* pending, int min_features) const;
  /// segment_by_motion: the object's moved segments in representation `r`, `pending_segment`
  /// (this move's, not yet stored; may be null) included, together; nothing when there are none.
  std::optional<LearnedView> MovedSegmentsSubject(Representation r, const LearnedView* pending_segment) const;
  /// What is recognised after a move in representation `r`: the accumulated features, else the
  /// moved segments, else `otherwise`.
  RecognitionSubject AfterMoveSubject(Representation r, const LearnedView* pending, const LearnedView* pending_segment,
                                      std::optional<LearnedView>* accumulated,
                                      const std::function<RecognitionSubject()>& otherwise) const;
  /// The fewest accumulated foveal features that are recognised (recognition_min_confirmed).
  int FovealMinAccumulated() const;
  /// The fewest accumulated features of `r` that are recognised: the foveal ones' above, the
  /// peripheral view's `recognition_min_points` (its objects hold a few dozen features).
  int MinAccumulated(Representation r) const;
  MotionFindingOptions MotionSearch() const;

  // Devices and the snapshot.
  void Publish(LearningSnapshot s);
  void Fail(LearningSnapshot& s, const std::string& error);
  /// A device fault in the step `in`: kPaused, to try `in` again (from `resume`).
  void Pause(LearningSnapshot& s, LearningStep in, const std::string& error);
  FeatureCloud Cloud(const CameraFrames& frames, bool foveal, const char* stage, LearningSnapshot& s) const;
  /// The points of `cloud` where the head looks at `at` (see recognition_fixation_radius).
  std::vector<int> FixationPoints(const FeatureCloud& cloud, const Eigen::Vector3d& at) const;
  bool GrabInto(CameraFrames* frames, const char* stage, LearningSnapshot& s);
  /// A saccade to `target` and the grab after it, timed (the gaze solution and the wall time).
  LookReport Look(const Eigen::Vector3d& target, LearningSnapshot& s);
  /// The plain object's view where the head looks at `at` in `frames` (segment_plain), timed;
  /// nothing when there is no table or no segment (the reason and outline in the snapshot).
  std::optional<LearnedView> SegmentView(const CameraFrames& frames, const Eigen::Vector3d& at,
                                         const Isometry3d& object_from_world, LearningSnapshot& s,
                                         cv::Mat* mask = nullptr) const;
  /// Where a corrective saccade looks (LearningOptions::corrective_search_radius): nothing when
  /// the plain object is segmented where the head looks, or no segment is near.
  std::optional<Eigen::Vector3d> CorrectiveTarget(const CameraFrames& frames, const Eigen::Vector3d& at,
                                                  LearningSnapshot& s) const;

  const Head& head_;
  HeadActuator& actuator_;
  FrameSource& cameras_;
  Teacher& teacher_;
  LearningOptions options_;
  ValidationOptions foveal_validation_;        // options_.validation with the foveal guided matching
  ValidationOptions peripheral_validation_;    // PeripheralRbmfOptions(options_)
  ValidationOptions peripheral_under_motion_;  // and under the foveal motion, with its gate
  LearningStep step_ = LearningStep::kStart;
  LearningStep paused_in_ = LearningStep::kStart;  // kPaused: the step to try again
  Resume resume_ = Resume::kStep;
  LearnedObject object_;
  int moves_ = 0, validated_moves_ = 0;

  // What the steps hand on.
  CameraFrames frames_;            // the last grab
  FeatureCloud start_peripheral_;  // the first view's peripheral cloud, before the saccade
  std::vector<Hypothesis> hypotheses_;
  int chosen_ = -1;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();  // where the head looks: the object's fixation point
  std::optional<PlaneModel> table_;                   // the table of the last peripheral perception (world)
  BeforeMove before_;
  std::optional<AfterMove> after_;
  std::vector<int> foveal_candidates_;  // the RBMF's candidates, in before_.foveal
  std::vector<float> segment_hue_;      // the plain object's segment before the move (empty: none)

  mutable std::mutex mutex_;
  std::shared_ptr<const LearningSnapshot> snapshot_;
  ResultListener on_foveal_result_;
};

}  // namespace saccade
