// The whole teaching procedure (LearningSession) on simulated YCB scenes with the simulated
// teacher, scored against the simulator's ground truth: precision and recall of the confirmed
// features of each representation, the validation rate of the moves, and the features
// accumulated after three moves. Needs an X display and the YCB data.
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "devices/camera/replay.h"
#include "devices/sim/random_scene.h"
#include "devices/sim/renderer.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/sim_teacher.h"
#include "engine/session/learning.h"
#include "engine/session/recording.h"
#include "tests/support/test_data.h"
#include "tests/support/ycb_scenes.h"

namespace saccade::sim {
namespace {

/// Confirmed features of one representation, scored per validated move.
struct Score {
  int confirmed = 0, correct = 0;  // confirmed features, of them on the taught object
  int on_object = 0;               // points of the "after" clouds on the object (recall's denominator)
  int correct_of_on_object = 0;
  int on_table = 0;  // confirmed features on the table top (z = 0 in the simulator's world)
  double depth_tolerance = 0.01;
  std::vector<int> accumulated;  // per session, after the last move
  void Add(const ViewState& view, const CameraRender& truth, const Isometry3d& camera_from_world, uint16_t object) {
    for (size_t i = 0; i < view.state.size(); ++i) {
      const bool on = test::OnObject(truth, camera_from_world, view.left_px[i], view.world[i], object, depth_tolerance);
      on_object += on;
      if (view.state[i] != FeatureState::kConfirmed) continue;
      ++confirmed;
      correct += on;
      correct_of_on_object += on;
      on_table += !on && test::IdAt(truth.ids, view.left_px[i]) == kIdBackground && std::abs(view.world[i].z()) < 0.003;
    }
  }
  double Precision() const { return confirmed ? static_cast<double>(correct) / confirmed : 0; }
  double Recall() const { return on_object ? static_cast<double>(correct_of_on_object) / on_object : 0; }
  double MeanAccumulated() const {
    double sum = 0;
    for (int a : accumulated) sum += a;
    return accumulated.empty() ? 0 : sum / static_cast<double>(accumulated.size());
  }
};

/// The representation's features, and how many of them have another within 1 mm in the object's
/// frame with a similar descriptor (about the foveal depth's precision at a metre: the same point
/// of the object counted twice; distinct corners of a texture are 2 mm or more apart there).
std::pair<int, int> SamePointTwice(const AccumulatedObject& object) {
  const auto& features = object.Features();
  std::vector<char> twice(features.size(), 0);
  for (size_t a = 0; a < features.size(); ++a) {
    for (size_t b = a + 1; b < features.size(); ++b) {
      if ((features[a].in_object - features[b].in_object).norm() > 0.001) continue;
      if (features[a].descriptor.empty() || features[b].descriptor.empty()) continue;
      if (cv::norm(features[a].descriptor, features[b].descriptor, cv::NORM_L2) > 250) continue;
      twice[b] = 1;
    }
  }
  return {static_cast<int>(features.size()), static_cast<int>(std::count(twice.begin(), twice.end(), 1))};
}

TEST(LearningOnSimulatedYcbScenes, ConfirmsPreciseFeaturesAndAccumulatesMoreInTheFovea) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const int scenes = std::getenv("SACCADE_LEARNING_SCENES") ? std::atoi(std::getenv("SACCADE_LEARNING_SCENES")) : 10;
  constexpr int kObjectsPerScene = 5;
  constexpr int kPushes = 3;
  std::array<Score, kNumRepresentations> score, tracked;
  score[0].depth_tolerance = 0.02;  // peripheral depth is about 3 times less precise (baseline x focal length)
  int sessions = 0, moves = 0, validated = 0, textured_moves = 0, textured_validated = 0;
  int peripheral_validated = 0, peripheral_alone = 0, from_fovea = 0, from_periphery = 0;
  // The RBMF representation's features after the first and the second move, summed over the
  // sessions whose two moves were validated: the object grows at every move, not only at the first.
  int after_first_move = 0, after_second_move = 0;
  // The RBMF representations' features, and those of them that are one point of the object twice.
  int rbmf_model_features = 0, rbmf_twice = 0;
  // The textured objects' validated moves that learned the moved part of the segment beside the
  // features (segment_every_view), and those parts' grid points on the object before the move.
  int segments_beside = 0, segment_points = 0, segment_points_on = 0;
  std::vector<double> engine_ms;
  std::set<std::string> objects_taught;
  // Every YCB object once: the sorted objects in sets of five, each set a random scene.
  const std::vector<std::string> refs = test::YcbMeshReferences(ycb);
  for (int n = 0; n < scenes; ++n) {
    const size_t k = static_cast<size_t>(n) % ((refs.size() + 4) / 5);  // the set; a second round re-arranges them
    const MeshLibrary set(std::vector<std::string>(
        refs.begin() + 5 * k, refs.begin() + std::min(refs.size(), 5 * static_cast<size_t>(k) + 5)));
    RandomSceneOptions placement;
    placement.objects = static_cast<int>(set.references().size());
    LoadedScene scene = RandomScene(setup.base, set, 400 + static_cast<uint64_t>(n), placement);
    SceneRenderer renderer(scene, setup.head);
    std::set<uint16_t> done;
    for (int taught = 0; taught < kObjectsPerScene; ++taught) {
      SimHead actuator(setup.head.model, setup.base.joints);
      SimCameras cameras(renderer, actuator);
      LearningOptions options;
      options.pushes = kPushes;
      SimTeacher teacher(scene, renderer, setup.head, actuator, "", 1000 * static_cast<uint64_t>(n) + taught);
      LearningSession session(setup.head, actuator, cameras, teacher, options);
      auto s = session.Step();
      ASSERT_EQ(s->step, LearningStep::kHypotheses) << s->error;
      // The largest hypothesis on an object not taught yet (ground truth only chooses it, as a
      // teacher pointing at an object would).
      const cv::Mat& ids0 = cameras.LastRender().cameras[Index(CameraId::kPeripheralLeft)].ids;
      const auto [chosen, object] = test::HypothesisOnNewObject(ids0, *s, done);
      if (chosen < 0) {
        std::printf("[ scene ] %d: %d taught, no hypothesis on another object (%zu hypotheses)\n", 400 + n, taught,
                    s->hypotheses.size());
        break;
      }
      done.insert(object);
      teacher.SetObject(scene.scene.objects[object - 2].name);
      ASSERT_TRUE(session.Choose(chosen));
      s = session.Step();  // saccade
      if (s->step != LearningStep::kReady) {
        std::printf("[ session ] scene %d: %s\n", 400 + n, s->error.c_str());
        continue;
      }
      ++sessions;
      const std::string name = scene.scene.objects[object - 2].name;
      objects_taught.insert(name);
      const cv::Mat& fovea_ids = cameras.LastRender().cameras[Index(CameraId::kFovealLeft)].ids;
      int foveal_on_object = 0;
      for (const auto& p : s->foveal.left_px) foveal_on_object += test::IdAt(fovea_ids, p) == object;
      const bool textured = foveal_on_object >= 50;
      double push_ms = 0;
      int after_first = -1;
      while (session.Current() == LearningStep::kReady) {
        const cv::Mat ids_before_move = cameras.LastRender().cameras[Index(CameraId::kFovealLeft)].ids.clone();
        const size_t sff_views = session.Object().views[static_cast<size_t>(Representation::kFovealSff)].size();
        s = session.Step();  // the teacher moves it, the peripheral view validates
        push_ms = s->ResultMs();
        const bool motion_found = s->step == LearningStep::kTracked;
        if (motion_found) {
          from_fovea += s->motion_source == MotionSource::kFoveal;
          from_periphery += s->motion_source == MotionSource::kPeripheral;
          const CameraRender peripheral_truth = cameras.LastRender().cameras[Index(CameraId::kPeripheralLeft)];
          const Isometry3d peripheral_pose =
              setup.head.WorldFromCamera(CameraId::kPeripheralLeft, s->frames.joints).inverse();
          s = session.Step();  // saccade, foveal validation, accumulation
          if (s->peripheral_validation && s->peripheral_validation->validated) {
            score[0].Add(s->peripheral, peripheral_truth, peripheral_pose, object);
            ++peripheral_validated;
            peripheral_alone += !s->peripheral_validation->under_known_motion;
          }
          push_ms += s->ResultMs();
          engine_ms.push_back(push_ms);
        }
        ASSERT_NE(s->step, LearningStep::kFailed) << s->error;
        const CameraRender& truth = cameras.LastRender().cameras[Index(CameraId::kFovealLeft)];
        const Isometry3d fovea_pose = setup.head.WorldFromCamera(CameraId::kFovealLeft, s->frames.joints).inverse();
        // The foveal view is the "after" cloud of whichever filter drew it; score each filter's
        // own confirmed features.
        for (const auto& [report, r] : {std::pair{s->foveal_rbmf, 1}, {s->foveal_sff, 2}}) {
          if (!motion_found || !report || !report->validated) continue;
          ViewState view = s->foveal;
          std::fill(view.state.begin(), view.state.end(), FeatureState::kOther);
          for (const auto& m : report->confirmed) view.state[static_cast<size_t>(m.after)] = FeatureState::kConfirmed;
          Score one;
          one.Add(view, truth, fovea_pose, object);
          score[static_cast<size_t>(r)].Add(view, truth, fovea_pose, object);
          if (one.Precision() < 0.99)
            std::printf("[ imprecise ] %s move %d: %d of %d\n", r == 1 ? "rbmf" : "sff", s->moves, one.correct,
                        one.confirmed);
        }
        // The object's features in the view after the move: those the representation tracks
        // there (confirmed by the move, carried by its motion or found again where it put them).
        for (int r : {1, 2}) {
          if (!motion_found) continue;
          ViewState view = s->foveal;
          std::fill(view.state.begin(), view.state.end(), FeatureState::kOther);
          for (int p : session.Object().Get(static_cast<Representation>(r)).TrackedPoints())
            view.state[static_cast<size_t>(p)] = FeatureState::kConfirmed;
          tracked[static_cast<size_t>(r)].Add(view, truth, fovea_pose, object);
        }
        const bool ok = session.Object().validated.back();
        if (motion_found && textured && ok) {
          const auto& views = session.Object().views[static_cast<size_t>(Representation::kFovealSff)];
          for (size_t v = sff_views; v < views.size(); ++v) {
            if (!views[v].segment) continue;
            ++segments_beside;
            for (const cv::Point2f& p : views[v].image) segment_points_on += test::IdAt(ids_before_move, p) == object;
            segment_points += static_cast<int>(views[v].image.size());
          }
        }
        const int rbmf_features = s->accumulated[static_cast<size_t>(Representation::kFovealRbmf)];
        if (s->moves == 1 && ok) after_first = rbmf_features;
        if (s->moves == 2 && ok && after_first >= 0) {
          after_first_move += after_first;
          after_second_move += rbmf_features;
        }
        ++moves;
        validated += ok;
        textured_moves += textured;
        textured_validated += textured && ok;
        std::printf("[ move ] scene %d %-24s %s: %s\n", 400 + n, name.c_str(), textured ? "textured" : "plain   ",
                    s->message.c_str());
      }
      const auto [features, twice] = SamePointTwice(session.Object().Get(Representation::kFovealRbmf));
      rbmf_model_features += features;
      rbmf_twice += twice;
      for (int r = 0; r < kNumRepresentations; ++r)
        score[static_cast<size_t>(r)].accumulated.push_back(s->accumulated[static_cast<size_t>(r)]);
    }
  }
  std::string taught_names;
  for (const auto& name : objects_taught) taught_names += " " + name;
  std::printf("[ measured ] objects taught:%s\n", taught_names.c_str());
  std::sort(engine_ms.begin(), engine_ms.end());
  std::printf(
      "[ measured ] %d sessions, %zu distinct objects, %d moves: %d validated (%.1f %%); textured %d of %d "
      "(%.1f %%)\n",
      sessions, objects_taught.size(), moves, validated, 100.0 * validated / std::max(1, moves), textured_validated,
      textured_moves, 100.0 * textured_validated / std::max(1, textured_moves));
  std::printf(
      "[ measured ] object's motion found in the foveal view %d, only in the peripheral view %d; "
      "peripheral view validated %d, by its RBMF alone %d\n",
      from_fovea, from_periphery, peripheral_validated, peripheral_alone);
  std::printf("[ measured ] foveal RBMF features after the first move %d, after the second %d\n", after_first_move,
              after_second_move);
  for (int r = 0; r < kNumRepresentations; ++r) {
    const Score& sc = score[static_cast<size_t>(r)];
    std::printf(
        "[ measured ] %-12s precision %.2f %% (%d of %d; on the table %d), recall %.1f %%, accumulated after %d "
        "moves: mean %.1f\n",
        RepresentationName(static_cast<Representation>(r)), 100 * sc.Precision(), sc.correct, sc.confirmed, sc.on_table,
        100 * sc.Recall(), kPushes, sc.MeanAccumulated());
  }
  std::printf("[ measured ] foveal RBMF features %d, of them one point of the object twice %d (%.2f %%)\n",
              rbmf_model_features, rbmf_twice, 100.0 * rbmf_twice / std::max(1, rbmf_model_features));
  for (int r : {1, 2}) {
    const Score& sc = tracked[static_cast<size_t>(r)];
    std::printf("[ measured ] %-12s tracked in the view after a move: precision %.2f %% (%d of %d), recall %.1f %%\n",
                RepresentationName(static_cast<Representation>(r)), 100 * sc.Precision(), sc.correct, sc.confirmed,
                100 * sc.Recall());
  }
  std::printf(
      "[ measured ] textured validated moves with the moved part of the segment learned: %d of %d; its grid "
      "points on the object %d of %d (%.1f %%)\n",
      segments_beside, textured_validated, segment_points_on, segment_points,
      100.0 * segment_points_on / std::max(1, segment_points));
  if (!engine_ms.empty())
    std::printf("[ measured ] engine time per move (teacher done -> foveal result): median %.0f ms, max %.0f ms\n",
                engine_ms[engine_ms.size() / 2], engine_ms.back());
  EXPECT_GE(sessions, std::min(20, 2 * scenes));
  EXPECT_GE(static_cast<int>(objects_taught.size()), std::min(12, scenes));
  EXPECT_GE(textured_validated, 0.95 * textured_moves);
  EXPECT_GT(after_second_move, 1.2 * after_first_move) << "the second move adds few features to the object";
  EXPECT_GE(score[0].Precision(), 0.99);
  EXPECT_GE(score[1].Precision(), 0.99);
  // Where an object stands on the table its outline meets the table's texture; a corner there
  // moves with the object but is the table's (foveal_off_table): without the check four in five of
  // the foveal filters' wrong features (0.7 and 1.5 % of what they confirm), and the SFF at 98 %.
  EXPECT_GE(score[2].Precision(), 0.99);
  EXPECT_LE(score[1].on_table + score[2].on_table, 0.001 * (score[1].confirmed + score[2].confirmed));
  // The foveal filters match the features again under the object's motion (guided matching), and
  // look in the images where it puts them for the RBMF's lost features and, backwards, for the
  // points the detector found only after the move (the image search): 67 % of the object's points
  // in the view after the move are confirmed by the RBMF, 62 % by the SFF. The clouds' stereo line
  // search adds points to that view that only one image's detector found, which the SFF, matching
  // by descriptors first, confirms less often.
  EXPECT_GE(score[1].Recall(), 0.66);
  EXPECT_GE(score[2].Recall(), 0.62);
  // The peripheral view searches its images both ways too: 55 %.
  EXPECT_GE(score[0].Recall(), 0.5);
  // The peripheral view follows the moves the fovea validated, also where its own RBMF could not
  // (the fovea's motion and its features seed it).
  EXPECT_GE(peripheral_validated, 0.95 * validated);
  // What the object's model follows into the view after a move, over every move whose motion was
  // found (validated by the filter or not), is as precise as what the validated moves confirmed
  // and holds as much of the object.
  EXPECT_GE(tracked[1].Precision(), 0.99);
  EXPECT_GE(tracked[2].Precision(), 0.95);
  EXPECT_GE(tracked[1].Recall(), 0.66);
  EXPECT_GE(tracked[2].Recall(), 0.62);
  // Every point of the object the moves confirmed is a feature of its own: distinct points of one
  // view never merge into one feature (merged by the radius alone, 121 remain of the 154 there are
  // without the stereo line search; 224 with it), and a point seen again is not a second feature
  // (2.0 % of the features are one point twice).
  EXPECT_GE(score[1].MeanAccumulated(), 170);
  EXPECT_GE(score[2].MeanAccumulated(), 170);
  EXPECT_LE(rbmf_twice, 0.025 * rbmf_model_features);
  EXPECT_GE(score[1].MeanAccumulated(), 3 * score[0].MeanAccumulated());
  EXPECT_GE(score[2].MeanAccumulated(), 3 * score[0].MeanAccumulated());
  // A textured object's validated moves learn the part of its segment that moved beside its
  // features (segment_every_view), and that part is the object.
  EXPECT_GE(segments_beside, 0.8 * textured_validated);
  EXPECT_GE(segment_points_on, 0.93 * segment_points);
}

/// A teacher who says "done" without moving anything.
struct IdleTeacher : Teacher {
  TeacherReply Move(const TeacherRequest&) override { return {true, "", "did nothing"}; }
};

/// A scene of the YCB objects whose hypothesis the session should learn, and the session's
/// devices, for the shorter tests below.
struct SceneSession {
  LoadedScene scene;
  SceneRenderer renderer;
  SimHead actuator;
  SimCameras cameras;
  SceneSession(const test::YcbScenes& setup, uint64_t seed)
      : scene(RandomScene(setup.base, setup.library, seed)),
        renderer(scene, setup.head),
        actuator(setup.head.model, setup.base.joints),
        cameras(renderer, actuator) {}
  /// The hypothesis of the session's first snapshot whose majority is an object, and that object.
  std::pair<int, uint16_t> ObjectHypothesis(const LearningSnapshot& s) const {
    return test::HypothesisOnNewObject(cameras.LastRender().cameras[Index(CameraId::kPeripheralLeft)].ids, s);
  }
  /// Runs `session` (teacher: `teacher`, on this scene) through its hypotheses, the saccade to the
  /// object's one and the teacher's first move; `*s` is the snapshot after the move, `*object` the
  /// object's id. Returns where the head looked before the move, or nothing when there is no
  /// object hypothesis, the object cannot be reached or the teacher found no room to move it.
  std::optional<Eigen::Vector3d> UpToTheMove(SimTeacher& teacher, LearningSession& session,
                                             std::shared_ptr<const LearningSnapshot>* s, uint16_t* object) const {
    *s = session.Step();
    int chosen = -1;
    std::tie(chosen, *object) = ObjectHypothesis(**s);
    if (chosen < 0) return std::nullopt;
    teacher.SetObject(scene.scene.objects[*object - 2].name);
    if (!session.Choose(chosen)) {
      ADD_FAILURE() << "the session refused its own hypothesis " << chosen;
      return std::nullopt;
    }
    *s = session.Step();
    if ((*s)->step != LearningStep::kReady) return std::nullopt;
    const Eigen::Vector3d target = (*s)->target;
    *s = session.Step();
    if (teacher.Moves().empty()) return std::nullopt;
    return target;
  }
};

TEST(LearningOnSimulatedYcbScenes, AMoveInWhichNothingMovedIsNotValidated) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  for (uint64_t seed = 400; seed < 403; ++seed) {
    SceneSession sim(setup, seed);
    IdleTeacher idle;
    LearningOptions options;
    options.pushes = 2;
    LearningSession session(setup.head, sim.actuator, sim.cameras, idle, options);
    const auto s = session.Run();
    ASSERT_EQ(s->step, LearningStep::kDone) << s->error;
    EXPECT_EQ(s->moves, 2);
    EXPECT_EQ(s->validated_moves, 0) << "scene " << seed << ": " << s->message;
    for (int r = 0; r < kNumRepresentations; ++r) EXPECT_EQ(s->accumulated[static_cast<size_t>(r)], 0);
  }
}

TEST(LearningOnSimulatedYcbScenes, AMovesFovealVerdictIsShownBeforeThePeripheralUpdateThatFollowsIt) {
  // The teacher waits on the verdict, not on the peripheral clouds and the segments after it.
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  int validated = 0;
  for (uint64_t seed = 400; seed < 404 && validated < 2; ++seed) {
    SceneSession sim(setup, seed);
    SimTeacher teacher(sim.scene, sim.renderer, setup.head, sim.actuator, "", seed);
    LearningOptions options;
    options.pushes = 1;
    LearningSession session(setup.head, sim.actuator, sim.cameras, teacher, options);
    std::vector<std::shared_ptr<const LearningSnapshot>> shown;
    session.OnFovealResult([&](std::shared_ptr<const LearningSnapshot> snapshot) { shown.push_back(snapshot); });
    std::shared_ptr<const LearningSnapshot> s;
    uint16_t object = 0;
    if (!sim.UpToTheMove(teacher, session, &s, &object) || s->step != LearningStep::kTracked) continue;
    EXPECT_TRUE(shown.empty()) << "a verdict before the move was validated: " << shown.front()->message;
    s = session.Step();  // the saccade, the foveal validation, then the peripheral update
    ASSERT_EQ(shown.size(), 1u) << s->message;
    const LearningSnapshot& verdict = *shown.front();
    validated += s->validated_moves;
    EXPECT_EQ(verdict.step, LearningStep::kTracked);
    EXPECT_EQ(verdict.moves, 1);
    EXPECT_EQ(verdict.validated_moves, s->validated_moves);
    ASSERT_TRUE(verdict.foveal_rbmf && s->foveal_rbmf);
    EXPECT_EQ(verdict.foveal_rbmf->confirmed.size(), s->foveal_rbmf->confirmed.size());
    EXPECT_EQ(verdict.foveal.world.size(), s->foveal.world.size());
    EXPECT_EQ(verdict.message.rfind(s->validated_moves ? "move 1 validated" : "move 1 not validated", 0), 0u)
        << verdict.message;
    EXPECT_FALSE(verdict.peripheral_validation) << "the verdict waited for the peripheral view";
    ASSERT_TRUE(s->peripheral_validation);
    // Its timings are those up to the result; the step's own go on with the work after it.
    const auto after_result = [](const LearningSnapshot& x) {
      return std::count_if(x.timings.begin(), x.timings.end(), [](const StageTime& t) { return t.after_result; });
    };
    EXPECT_EQ(after_result(verdict), 0);
    EXPECT_GT(after_result(*s), 0);
    EXPECT_DOUBLE_EQ(verdict.ResultMs(), s->ResultMs());
    std::printf("[ measured ] scene %d: the verdict after %.0f ms of engine time, the step after %.0f ms more\n",
                static_cast<int>(seed), verdict.ResultMs(), [&] {
                  double ms = 0;
                  for (const StageTime& t : s->timings) ms += t.after_result && !t.device ? t.ms : 0;
                  return ms;
                }());
  }
  EXPECT_GE(validated, 1) << "no scene had a validated move to show";
}

TEST(LearningOnSimulatedYcbScenes, AMotionThatTooFewFeaturesFollowTellsWhereToLook) {
  // With `min_confirmed` out of reach no tracking validates, as for a small object of a few
  // features (the Rubik's cube of the experiment's seed 2: 5 followed its move, 6 are needed).
  // The motion the foveal tracking found is still where the head looks, and the foveal
  // validation there decides; without it the move is not tracked and the head stays.
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  int moves = 0, guessed = 0, tracked_without = 0;
  double worst = 0;
  for (uint64_t seed = 430; seed < 436; ++seed) {
    for (const bool guess : {true, false}) {
      SceneSession sim(setup, seed);
      SimTeacher teacher(sim.scene, sim.renderer, setup.head, sim.actuator, "", seed);
      LearningOptions options;
      options.pushes = 1;
      options.validation.min_confirmed = 1000;
      options.peripheral_min_confirmed = 1000;
      options.motion_strategies = {MotionSource::kFoveal, MotionSource::kPeripheral};
      if (guess) options.motion_strategies.push_back(MotionSource::kWeakTracking);
      LearningSession session(setup.head, sim.actuator, sim.cameras, teacher, options);
      std::shared_ptr<const LearningSnapshot> s;
      uint16_t object = 0;
      const std::optional<Eigen::Vector3d> target = sim.UpToTheMove(teacher, session, &s, &object);
      if (!target) break;
      if (!guess) {
        tracked_without += s->step == LearningStep::kTracked;
        continue;
      }
      ++moves;
      if (s->step != LearningStep::kTracked) continue;
      EXPECT_EQ(s->motion_source, MotionSource::kWeakTracking) << s->message;
      ++guessed;
      const TeacherMove& move = teacher.Moves().back();
      const Eigen::Vector2d truth(move.after.x - move.before.x, move.after.y - move.before.y);
      s = session.Step();  // the saccade there, and the foveal validation (which cannot validate)
      EXPECT_EQ(s->validated_moves, 0);
      // The message says why each filter refused the move: here the 1000 features it needs.
      EXPECT_NE(s->message.find("not validated (RBMF: "), std::string::npos) << s->message;
      EXPECT_NE(s->message.find("1000 in all"), std::string::npos) << s->message;
      const double error = ((s->target - *target).head<2>() - truth).norm();
      worst = std::max(worst, error);
      std::printf("[ weak tracking ] scene %d: moved %.1f cm, looked %.1f cm off\n", static_cast<int>(seed),
                  100 * move.Shift(), 100 * error);
    }
  }
  std::printf(
      "[ measured ] %d moves: %d looked for where the unvalidated foveal motion put the object; worst %.1f cm "
      "off; tracked without that: %d\n",
      moves, guessed, 100 * worst, tracked_without);
  EXPECT_GE(moves, 4);
  EXPECT_GE(guessed, moves - 1);
  EXPECT_EQ(tracked_without, 0);
  EXPECT_LT(worst, 0.03) << "metres: where the weak tracking put the object against where the teacher did";
}

TEST(LearningOnSimulatedYcbScenes, AnObjectMovedOutOfTheFovealViewIsFoundInThePeripheralViewOrByTheChange) {
  // Moves of 25-30 cm take the object out of the foveal images (about 40 cm wide at 1 m): its
  // motion can only come from the peripheral view, and the head must find it there again. Where
  // the peripheral view does not find it either, the object is looked for where the left
  // peripheral image changed (away from where it stood), and the foveal validation after the
  // saccade finds the motion. Each move is made again without that: then it is not tracked, and
  // the head stays where the object was.
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  TeacherOptions far;
  far.min_shift = 0.25;
  far.max_shift = 0.30;
  far.max_rotation = 0.1;
  int moves = 0, found_peripheral = 0, found_foveal = 0, refound = 0;
  int by_change = 0, refound_by_change = 0, validated_by_change = 0;
  double worst_error = 0, worst_change_error = 0;
  for (uint64_t seed = 410; seed < 418; ++seed) {
    MotionSource source = MotionSource::kNone;  // with the change
    for (const bool find_lost : {true, false}) {
      SceneSession sim(setup, seed);
      SimTeacher teacher(sim.scene, sim.renderer, setup.head, sim.actuator, "", seed, far);
      LearningOptions options;
      options.pushes = 1;
      options.validation.max_motion = 0.4;
      // Without the change (and the weak tracking after it, which may then find a motion that too
      // few features follow): only the views' own tracking.
      if (!find_lost)
        options.motion_strategies =
            Without(Without(options.motion_strategies, MotionSource::kChange), MotionSource::kWeakTracking);
      LearningSession session(setup.head, sim.actuator, sim.cameras, teacher, options);
      std::shared_ptr<const LearningSnapshot> s;
      uint16_t object = 0;
      const std::optional<Eigen::Vector3d> target = sim.UpToTheMove(teacher, session, &s, &object);
      if (!target) break;
      if (!find_lost) {
        // The same move without the change: tracked exactly when a view tracked it before.
        EXPECT_EQ(s->step == LearningStep::kTracked,
                  source == MotionSource::kFoveal || source == MotionSource::kPeripheral)
            << "scene " << seed << ": " << s->message;
        continue;
      }
      ++moves;
      if (s->step != LearningStep::kTracked) continue;
      source = s->motion_source;
      found_peripheral += source == MotionSource::kPeripheral;
      found_foveal += source == MotionSource::kFoveal;
      by_change += source == MotionSource::kChange;
      // Where the session thinks the object went, against where the teacher put it.
      const TeacherMove& move = teacher.Moves().back();
      const Eigen::Vector2d truth(move.after.x - move.before.x, move.after.y - move.before.y);
      s = session.Step();  // the saccade to it, and the foveal validation
      const double error = ((s->target - *target).head<2>() - truth).norm();
      double& worst = source == MotionSource::kChange ? worst_change_error : worst_error;
      worst = std::max(worst, error);
      const cv::Mat& ids = sim.cameras.LastRender().cameras[Index(CameraId::kFovealLeft)].ids;
      const bool centred = test::IdAt(ids, ids.cols / 2.0, ids.rows / 2.0) == object;
      refound += centred && source != MotionSource::kChange;
      refound_by_change += centred && source == MotionSource::kChange;
      validated_by_change += source == MotionSource::kChange && s->validated_moves == 1;
      std::printf("[ far move ] scene %d: moved %.0f cm, found in the %s view, target off by %.1f cm; %s\n",
                  static_cast<int>(seed), 100 * move.Shift(), MotionSourceName(source), 100 * error,
                  s->message.c_str());
    }
  }
  std::printf(
      "[ measured ] %d far moves: motion found in the peripheral view %d, foveal %d, object at the foveal "
      "centre again %d; not tracked but looked for where the image changed %d, object at the foveal centre %d, "
      "validated %d\n",
      moves, found_peripheral, found_foveal, refound, by_change, refound_by_change, validated_by_change);
  // Reached: 3 of 8 tracked by the peripheral view. Its hypotheses have 6-30 features, and the
  // descriptors of a 50-pixel object change with the background behind it when it moves this far,
  // so that most of them match nothing after the move. The other 5 were looked for where the image
  // changed: all 5 at the foveal centre, 4 validated; the displacement so guessed was 1-17 cm
  // off (the region's centroid on the object's face, or on the place it left and went to when
  // the two touch). These floors guard what is reached.
  EXPECT_GE(moves, 5);
  EXPECT_GE(found_peripheral, 3);
  EXPECT_GE(refound, found_peripheral);
  EXPECT_LT(worst_error, 0.03) << "metres: the object's displacement as the peripheral view estimated it";
  EXPECT_GE(found_peripheral + found_foveal + by_change, moves - 1);
  EXPECT_EQ(refound_by_change, by_change);
  EXPECT_GE(validated_by_change, by_change - 1);
  EXPECT_LT(worst_change_error, 0.2) << "metres: the displacement guessed from the change against the true one";
}

/// Cameras that disappear after a number of grabs (until `left` is set again).
struct FlakyCameras : FrameSource {
  FrameSource& inner;
  int left;
  FlakyCameras(FrameSource& cameras, int grabs) : inner(cameras), left(grabs) {}
  FrameResult Grab() override {
    if (left-- > 0) return inner.Grab();
    return {false, "/dev/video0: device disappeared", {}};
  }
};

/// A head controller that is unplugged while `unplugged` is set: its moves fail as a fault.
struct FlakyHead : HeadActuator {
  HeadActuator& inner;
  bool unplugged = false;
  explicit FlakyHead(HeadActuator& head) : inner(head) {}
  JointState State() const override { return inner.State(); }
  const std::array<JointLimit, kNumJoints>& Limits() const override { return inner.Limits(); }
  HeadMoveResult MoveTo(const JointState& target) override {
    if (!unplugged) return inner.MoveTo(target);
    HeadMoveResult r;
    r.error = "Pololu Maestro 00012345: the device is gone (unplugged?)";
    r.fault = true;
    r.reached = inner.State();
    return r;
  }
};

/// Counts the moves it makes.
struct CountingTeacher : Teacher {
  Teacher& inner;
  int moves = 0;
  explicit CountingTeacher(Teacher& t) : inner(t) {}
  TeacherReply Move(const TeacherRequest& request) override {
    ++moves;
    return inner.Move(request);
  }
};

TEST(LearningOnSimulatedYcbScenes, DeviceFaultsPauseTheSessionWhichKeepsItsDataAndResumes) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  SceneSession sim(setup, 402);
  SimTeacher sim_teacher(sim.scene, sim.renderer, setup.head, sim.actuator, "", 7);
  CountingTeacher teacher(sim_teacher);
  FlakyCameras cameras(sim.cameras, 4);  // start, saccade, move 1 (2 grabs); not the grab after move 2
  FlakyHead head(sim.actuator);
  LearningOptions options;
  options.pushes = 3;
  LearningSession session(setup.head, head, cameras, teacher, options);
  const auto rbmf = static_cast<size_t>(Representation::kFovealRbmf);

  // The cameras go right after the teacher's second move: paused, with move 1's features.
  const auto s = session.Run();
  ASSERT_EQ(s->step, LearningStep::kPaused) << s->message;
  EXPECT_EQ(s->paused_in, LearningStep::kReady);
  EXPECT_NE(s->error.find("device disappeared"), std::string::npos) << s->error;
  EXPECT_EQ(s->moves, 2);
  EXPECT_EQ(teacher.moves, 2);
  EXPECT_EQ(s->validated_moves, 1);
  const int kept = s->accumulated[rbmf];
  EXPECT_GT(kept, 0) << "what move 1 confirmed is kept";
  ASSERT_NE(s->object, nullptr);
  EXPECT_EQ(s->object->Get(Representation::kFovealRbmf).size(),
            session.Object().Get(Representation::kFovealRbmf).size());

  // Still gone: trying again pauses again, and the teacher is not asked to move it again.
  const auto again = session.Run();
  EXPECT_EQ(again->step, LearningStep::kPaused);
  EXPECT_EQ(teacher.moves, 2);
  EXPECT_EQ(again->accumulated[rbmf], kept);

  // The cameras are back, and the head controller goes during the saccade to the moved object.
  cameras.left = 1000;
  head.unplugged = true;
  const auto t = session.Run();
  ASSERT_EQ(t->step, LearningStep::kPaused) << t->message;
  EXPECT_EQ(t->paused_in, LearningStep::kTracked);
  EXPECT_NE(t->error.find("the device is gone"), std::string::npos) << t->error;
  EXPECT_EQ(teacher.moves, 2);
  EXPECT_EQ(t->accumulated[rbmf], kept);

  // Both back: the session goes on from the interrupted saccade and finishes its three moves.
  head.unplugged = false;
  const auto done = session.Run();
  ASSERT_EQ(done->step, LearningStep::kDone) << done->error;
  EXPECT_EQ(done->moves, 3);
  EXPECT_EQ(teacher.moves, 3);
  EXPECT_GE(done->validated_moves, 2) << "the move made before the cameras went is validated after they came back";
  EXPECT_GE(done->accumulated[rbmf], kept);
}

TEST(LearningOnSimulatedYcbScenes, AReplayedSessionConfirmsTheSameFeatures) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const std::string dir = ::testing::TempDir() + "/saccade_replay_test";
  std::filesystem::remove_all(dir);
  SceneSession sim(setup, 402);
  SimTeacher teacher(sim.scene, sim.renderer, setup.head, sim.actuator, "", 7);
  LearningOptions options;
  options.pushes = 2;
  RecordingHeader header{sim.actuator.State(), sim.actuator.Limits(), DefaultHeadDirectory(),
                         setup.head.world_from_base};
  LearnedObject live;
  {
    SessionRecorder recorder(dir, header);
    RecordingFrameSource cameras(sim.cameras, recorder);
    RecordingHead head(sim.actuator, recorder);
    RecordingTeacher recorded_teacher(teacher, recorder);
    LearningSession session(setup.head, head, cameras, recorded_teacher, options);
    auto s = session.Step();
    recorder.Inputs(s->chosen, options.pushes, options.foveal_rbmf, options.foveal_sff);
    s = session.Run();
    ASSERT_EQ(s->step, LearningStep::kDone) << s->error;
    ASSERT_GT(s->validated_moves, 0) << s->message;
    live = session.Object();
  }
  // A recording is never overwritten.
  EXPECT_THROW(SessionRecorder(dir, header), std::runtime_error);

  ReplayDevices replay(dir);
  ASSERT_NE(replay.Inputs(), nullptr);
  LearningOptions again = options;
  again.chosen_hypothesis = replay.Inputs()->hypothesis;
  Head head = setup.head;
  head.world_from_base = replay.recording().header.world_from_base;
  LearningSession session(head, replay.head(), replay.cameras(), replay.teacher(), again);
  const auto s = session.Run();
  ASSERT_EQ(s->step, LearningStep::kDone) << s->error;
  EXPECT_EQ(replay.position(), replay.recording().events.size()) << "every recorded event replayed";
  for (int r = 0; r < kNumRepresentations; ++r) {
    const auto& a = live.representations[static_cast<size_t>(r)].Features();
    const auto& b = session.Object().representations[static_cast<size_t>(r)].Features();
    ASSERT_EQ(a.size(), b.size()) << RepresentationName(static_cast<Representation>(r));
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].in_object, b[i].in_object);
      EXPECT_EQ(cv::norm(a[i].descriptor, b[i].descriptor, cv::NORM_L1), 0.0);
      EXPECT_EQ(a[i].observations, b[i].observations);
    }
  }
  EXPECT_TRUE(live.world_from_object.isApprox(session.Object().world_from_object, 0));
  EXPECT_EQ(live.validated, session.Object().validated);

  // Another choice of hypothesis makes the session ask for another saccade: the replay says so.
  LearningOptions other = options;
  other.chosen_hypothesis = replay.Inputs()->hypothesis + 1;
  ReplayDevices replay2(dir);
  LearningSession diverging(head, replay2.head(), replay2.cameras(), replay2.teacher(), other);
  const auto d = diverging.Run();
  EXPECT_EQ(d->step, LearningStep::kFailed);
  EXPECT_NE(d->error.find("diverged"), std::string::npos) << d->error;
  std::filesystem::remove_all(dir);
}

/// The segment views a plain object's session learned, scored against the id pass of the view
/// before each move (the last one the head saw the object in, ready for the move).
struct SegmentViewsLearned {
  bool shown = false;  ///< the teacher's move showed the object (FindByMotion)
  bool foveal = false, peripheral = false;
  int foveal_on = 0, foveal_points = 0, peripheral_on = 0, peripheral_points = 0;
};

/// Teaches object `i` of `base_scene` (4 moves) and scores the segment views it learns.
SegmentViewsLearned LearnPlainObject(const test::YcbScenes& setup, const LoadedScene& base_scene, size_t i,
                                     bool peripheral_segments) {
  LoadedScene scene = base_scene;
  SceneRenderer renderer(scene, setup.head);
  SimHead actuator(setup.head.model, setup.base.joints);
  SimCameras cameras(renderer, actuator);
  SimTeacher teacher(scene, renderer, setup.head, actuator, scene.scene.objects[i].name, 30 + i);
  LearningOptions options;
  options.pushes = 4;
  options.peripheral_segments = peripheral_segments;
  LearningSession session(setup.head, actuator, cameras, teacher, options);
  SegmentViewsLearned out;
  auto s = session.Step();
  EXPECT_EQ(s->step, LearningStep::kHypotheses) << s->error;
  out.shown = s->step == LearningStep::kHypotheses && session.FindByMotion();
  if (!out.shown) return out;
  const auto id = static_cast<uint16_t>(i + 2);
  // The new segment views of representation `r` since `seen`, scored against `ids`.
  auto score = [&](Representation r, size_t* seen, const cv::Mat& ids, bool* any, int* on, int* points) {
    const auto& views = s->object->views[static_cast<size_t>(r)];
    for (size_t k = *seen; k < views.size(); ++k) {
      if (!views[k].segment) continue;
      *any = true;
      EXPECT_FALSE(ids.empty());
      if (ids.empty()) continue;
      for (const cv::Point2f& p : views[k].image) *on += test::IdAt(ids, p) == id;
      *points += static_cast<int>(views[k].image.size());
    }
    *seen = views.size();
  };
  size_t foveal_seen = 0, peripheral_seen = 0;
  cv::Mat foveal_ids, peripheral_ids;
  while (s->step != LearningStep::kDone && s->step != LearningStep::kFailed) {
    s = session.Step();
    score(Representation::kFovealSff, &foveal_seen, foveal_ids, &out.foveal, &out.foveal_on, &out.foveal_points);
    score(Representation::kPeripheral, &peripheral_seen, peripheral_ids, &out.peripheral, &out.peripheral_on,
          &out.peripheral_points);
    if (s->step == LearningStep::kReady) {
      const auto& truth = cameras.LastRender().cameras;
      foveal_ids = truth[Index(CameraId::kFovealLeft)].ids.clone();
      peripheral_ids = truth[Index(CameraId::kPeripheralLeft)].ids.clone();
    }
  }
  EXPECT_NE(s->step, LearningStep::kFailed) << s->error;
  return out;
}

// Plain objects (a banana, a pear, a sponge, a wood block on the wooden table) give the feature
// filters too few points; the teacher shows each with a move, and the session learns its views
// from the object segmented where the head looks, the part of the segment that each move moved.
// Scored against the id pass of the view before the move: the views' grid points lie on the object
// (measured: 1,127 of 1,143, 98.6 %; the segments after the moves, learned when their hue matched
// the one before, segment_by_motion false: 931 of 993, 93.8 %), and so do those of the moved parts'
// peripheral views (peripheral_segments) in the peripheral image (464 of 471, 98.5 %); without them
// the peripheral view learns no segment.
TEST(LearningOnSimulatedYcbScenes, PlainObjectsAreLearnedFromTheirSegments) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const std::vector<std::string> names = {"011_banana", "016_pear", "026_sponge", "036_wood_block"};
  const std::vector<std::string> refs = test::YcbReferences(names);
  const MeshLibrary library(refs);
  RandomSceneOptions placement;
  placement.objects = static_cast<int>(refs.size());
  const LoadedScene base_scene = RandomScene(setup.base, library, 5, placement);
  SegmentViewsLearned all;
  int learned = 0, peripheral_learned = 0;
  for (size_t i = 0; i < base_scene.scene.objects.size(); ++i) {
    const SegmentViewsLearned one = LearnPlainObject(setup, base_scene, i, true);
    learned += one.foveal;
    peripheral_learned += one.peripheral;
    all.foveal_on += one.foveal_on;
    all.foveal_points += one.foveal_points;
    all.peripheral_on += one.peripheral_on;
    all.peripheral_points += one.peripheral_points;
  }
  // Without peripheral_segments, the first object's session: foveal segments, no peripheral ones.
  const SegmentViewsLearned without = LearnPlainObject(setup, base_scene, 0, false);
  std::printf(
      "learned %d, %d of %d grid points on the object; peripheral segment views learned for %d, %d of %d grid points "
      "on the object (without peripheral_segments: foveal %d, peripheral %d)\n",
      learned, all.foveal_on, all.foveal_points, peripheral_learned, all.peripheral_on, all.peripheral_points,
      without.foveal, without.peripheral);
  EXPECT_GE(learned, 3) << "plain objects learned from segments, of 4";
  ASSERT_GT(all.foveal_points, 0);
  EXPECT_GE(static_cast<double>(all.foveal_on) / all.foveal_points, 0.96)
      << all.foveal_on << " of " << all.foveal_points << " grid points on the object";
  EXPECT_EQ(peripheral_learned, learned) << "every object learned from foveal segments has peripheral ones";
  ASSERT_GT(all.peripheral_points, 0);
  EXPECT_GE(static_cast<double>(all.peripheral_on) / all.peripheral_points, 0.9)
      << all.peripheral_on << " of " << all.peripheral_points << " peripheral grid points on the object";
  EXPECT_TRUE(without.foveal) << "the session without the switch learns foveal segments";
  EXPECT_FALSE(without.peripheral);
}

}  // namespace
}  // namespace saccade::sim
