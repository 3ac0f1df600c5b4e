// Objects without a peripheral hypothesis of their own, on simulated YCB scenes: the simulated
// teacher keeps the object in view when moving it, and the session finds an object the teacher
// moves by what changed (LearningSession::FindByMotion), then looks at it. Needs an X display and
// the YCB data.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <iterator>

#include "devices/sim/random_scene.h"
#include "devices/sim/renderer.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/sim_teacher.h"
#include "engine/session/learning.h"
#include "tests/support/test_data.h"
#include "tests/support/ycb_scenes.h"

namespace saccade::sim {
namespace {

// Plain, small or low objects: the ones that get no peripheral hypothesis of their own.
const std::vector<std::string> kPlain = {"data:ycb/016_pear", "data:ycb/011_banana", "data:ycb/026_sponge",
                                         "data:ycb/025_mug", "data:ycb/036_wood_block"};

// Crowded scenes (small clearance), where moves behind a neighbour are easy to draw.
RandomSceneOptions Crowded() {
  RandomSceneOptions crowded;
  crowded.clearance = 0.01;
  crowded.region_min = {0.80, -0.18};
  crowded.region_max = {1.00, 0.18};
  return crowded;
}

int Visible(SceneRenderer& renderer, const JointState& q, size_t object) {
  return cv::countNonZero(renderer.RenderIds(q, CameraId::kPeripheralLeft) == ObjectId(object));
}

TEST(ShowingObjects, TheSimulatedTeacherKeepsTheObjectInView) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const RandomSceneOptions crowded = Crowded();
  int moves = 0, hidden_without = 0, hidden_with = 0;
  for (const double keep : {0.0, 0.7}) {
    for (uint64_t seed = 600; seed < 606; ++seed) {
      LoadedScene scene = RandomScene(setup.base, setup.library, seed, crowded);
      SceneRenderer renderer(scene, setup.head);
      SimHead actuator(setup.head.model, setup.base.joints);
      TeacherOptions options;
      options.min_visible_kept = keep;
      options.min_visible_shown = 0;  // the keeping check alone
      for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
        SimTeacher teacher(scene, renderer, setup.head, actuator, scene.scene.objects[i].name, seed * 10 + i, options);
        for (int push = 1; push <= 3; ++push) {
          const int before = Visible(renderer, setup.base.joints, i);
          ASSERT_TRUE(teacher.Move({push, Eigen::Vector3d::Zero(), ""}).ok);
          const int after = Visible(renderer, setup.base.joints, i);
          const bool hid = before > 0 && after < 0.7 * before;
          (keep > 0 ? hidden_with : hidden_without) += hid;
          moves += keep > 0;
        }
      }
    }
  }
  std::printf("[ measured ] moves that hid more than 30 %% of the object: %d of %d without the check, %d with it\n",
              hidden_without, moves, hidden_with);
  EXPECT_GE(hidden_without, 3) << "the scenes must give the check something to do";
  EXPECT_LE(hidden_with, hidden_without / 4);
}

// The pixels of `object` the left peripheral camera would see with the other objects away.
int VisibleAlone(LoadedScene& scene, SceneRenderer& renderer, const JointState& q, size_t object) {
  const std::vector<SceneObject> objects = scene.scene.objects;
  for (size_t j = 0; j < objects.size(); ++j)
    if (j != object) scene.scene.objects[j].x -= 100;
  renderer.UpdateObjectPoses(scene);
  const int alone = Visible(renderer, q, object);
  scene.scene.objects = objects;
  renderer.UpdateObjectPoses(scene);
  return alone;
}

TEST(ShowingObjects, TheSimulatedTeacherShowsAHalfHiddenObjectInFull) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const RandomSceneOptions crowded = Crowded();
  const JointState& q = setup.base.joints;
  // The teachers compared: no showing check; lateral moves only; and pulling the object out.
  struct Variant {
    const char* name;
    double show, pull_out;
  };
  const Variant variants[] = {{"without the check", 0.0, 0.0},
                              {"with lateral moves only", 0.85, 0.0},
                              {"pulled out when those do not show it", 0.85, TeacherOptions{}.show_max_shift}};
  int hidden = 0;
  std::array<int, std::size(variants)> shown{};
  double longest_pull = 0;
  for (size_t v = 0; v < shown.size(); ++v) {
    for (uint64_t seed = 600; seed < 606; ++seed) {
      LoadedScene scene = RandomScene(setup.base, setup.library, seed, crowded);
      SceneRenderer renderer(scene, setup.head);
      SimHead actuator(setup.head.model, q);
      TeacherOptions options;
      options.min_visible_shown = variants[v].show;
      options.show_max_shift = variants[v].pull_out;
      for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
        const int alone = VisibleAlone(scene, renderer, q, i);
        if (Visible(renderer, q, i) >= 0.85 * alone) continue;  // in full view already
        hidden += v == 0;
        SimTeacher teacher(scene, renderer, setup.head, actuator, scene.scene.objects[i].name, seed * 10 + i, options);
        ASSERT_TRUE(teacher.Move({1, Eigen::Vector3d::Zero(), ""}).ok);
        const bool full = Visible(renderer, q, i) >= 0.85 * VisibleAlone(scene, renderer, q, i);
        shown[v] += full;
        if (v == 2) longest_pull = std::max(longest_pull, teacher.Moves().back().Shift());
        scene.scene.objects[i] = teacher.Moves().back().before;  // each object from the same scene
        renderer.UpdateObjectPoses(scene);
      }
    }
  }
  std::printf("[ measured ] half-hidden objects: %d; seen in full (85 %%) after one move:", hidden);
  for (size_t v = 0; v < shown.size(); ++v) std::printf(" %d %s;", shown[v], variants[v].name);
  std::printf(" longest move %.1f cm\n", 100 * longest_pull);
  EXPECT_GE(hidden, 5) << "the scenes must give the check something to do";
  EXPECT_GE(shown[1], shown[0] + hidden / 3);
  // Pulled out, nearly every one is shown in full, and no further than the limit.
  EXPECT_GE(shown[2], shown[1] + hidden / 4);
  EXPECT_GE(shown[2], 0.85 * hidden);
  EXPECT_LE(longest_pull, TeacherOptions{}.show_max_shift + 1e-9);
}

TEST(ShowingObjects, AnObjectWithoutAHypothesisIsFoundByItsMoveAndLookedAt) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const MeshLibrary plain(kPlain);
  int without = 0, found = 0, in_fovea = 0;
  int recognised_on = 0, recognised_n = 0, view_on = 0, view_n = 0, narrowed = 0;
  for (uint64_t seed = 620; seed < 626; ++seed) {
    LoadedScene scene = RandomScene(setup.base, plain, seed);
    SceneRenderer renderer(scene, setup.head);
    for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
      SimHead actuator(setup.head.model, setup.base.joints);
      SimCameras cameras(renderer, actuator);
      SimTeacher teacher(scene, renderer, setup.head, actuator, scene.scene.objects[i].name, seed * 10 + i);
      LearningOptions options;
      options.pushes = 1;
      LearningSession session(setup.head, actuator, cameras, teacher, options);
      const auto s = session.Step();
      if (s->step != LearningStep::kHypotheses) continue;  // no hypotheses at all: FindByMotion needs the step
      const cv::Mat ids = cameras.LastRender().cameras[Index(CameraId::kPeripheralLeft)].ids;
      bool own = false;
      for (const Hypothesis& h : s->hypotheses) {
        own = own || test::MajorityId(ids, h.points, [&](int k) {
                       return s->peripheral.left_px[static_cast<size_t>(k)];
                     }) == ObjectId(i);
      }
      if (own) continue;
      ++without;
      if (!session.FindByMotion()) {
        std::printf("[ note ] seed %llu, %s: %s\n", static_cast<unsigned long long>(seed),
                    scene.scene.objects[i].name.c_str(), session.Snapshot()->message.c_str());
        continue;
      }
      ++found;
      const auto shown = session.Snapshot();
      EXPECT_EQ(shown->step, LearningStep::kHypotheses);
      EXPECT_EQ(shown->chosen, static_cast<int>(shown->hypotheses.size()) - 1) << "the new hypothesis is chosen";
      const auto looked = session.Step();
      ASSERT_EQ(looked->step, LearningStep::kReady) << looked->error;
      // After the saccade the object fills part of the foveal view around its centre.
      const cv::Mat fovea = cameras.LastRender().cameras[Index(CameraId::kFovealLeft)].ids;
      const cv::Mat centre = fovea(cv::Rect(fovea.cols / 4, fovea.rows / 4, fovea.cols / 2, fovea.rows / 2));
      in_fovea += cv::countNonZero(centre == ObjectId(i)) >= 0.02 * centre.total();
      // The initial hypothesis that is recognised, against the whole foveal view.
      if (looked->recognised.size() >= looked->foveal.left_px.size()) continue;  // the whole view
      ++narrowed;
      const auto on = [&](size_t k) { return test::IdAt(fovea, looked->foveal.left_px[k]) == ObjectId(i); };
      for (int k : looked->recognised) recognised_on += on(static_cast<size_t>(k));
      recognised_n += static_cast<int>(looked->recognised.size());
      for (size_t k = 0; k < looked->foveal.left_px.size(); ++k) view_on += on(k);
      view_n += static_cast<int>(looked->foveal.left_px.size());
    }
  }
  std::printf(
      "[ measured ] objects without a hypothesis of their own: %d; found by their move: %d; in the foveal "
      "centre after the saccade: %d\n",
      without, found, in_fovea);
  std::printf(
      "[ measured ] initial foveal hypothesis narrower than the view for %d of %d: on the object %d of %d points "
      "(their whole views: %d of %d)\n",
      narrowed, found, recognised_on, recognised_n, view_on, view_n);
  EXPECT_GE(without, 8) << "the plain objects must lack hypotheses for this test to mean anything";
  EXPECT_GE(found, 0.9 * without);
  EXPECT_GE(in_fovea, 0.9 * found);
  // Plain objects have few points near their (few) peripheral points. Where at least 3 points
  // stand above the table around where the head looks (26 of 26), those are the hypothesis: most
  // of them are the object's (measured 70 %, against 5.0 % of their whole views).
  EXPECT_GE(narrowed, 10);
  EXPECT_GT(static_cast<double>(recognised_on) / std::max(1, recognised_n), 0.6);
  EXPECT_LT(static_cast<double>(view_on) / std::max(1, view_n), 0.3);
}

// Whether `at` (world) projects onto `object`'s pixels in the left peripheral camera, or within
// `margin` pixels of them.
bool ProjectsOnto(SceneRenderer& renderer, const Head& head, const JointState& q, size_t object,
                  const Eigen::Vector3d& at, int margin) {
  const cv::Mat on = renderer.RenderIds(q, CameraId::kPeripheralLeft) == ObjectId(object);
  const StereoGeometry g = HeadStereo(head, q, false);
  const auto px = g.left.Project(g.world_from_left.inverse() * at);
  if (!px) return false;
  const cv::Rect around(static_cast<int>(px->x()) - margin, static_cast<int>(px->y()) - margin, 2 * margin + 1,
                        2 * margin + 1);
  const cv::Rect inside = around & cv::Rect(0, 0, on.cols, on.rows);
  return !inside.empty() && cv::countNonZero(on(inside)) > 0;
}

// The experiment's arrangements (five objects 4 cm apart) and its teacher, who pulls a half-hidden
// object out into view: the session places the object it was shown where the change shows
// something above the table that was the table before (show_where_it_arrived), or, without that,
// on the whole change, which covers the place it left too. Its hypothesis holds the changed
// points around that place (show_points_around), or the arrived part's only, which miss the
// object where it overlaps the place it left.
TEST(ShowingObjects, AShownObjectIsPlacedWhereItArrivedAndItsHypothesisHoldsItsChangedPoints) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const JointState& q = setup.base.joints;
  RandomSceneOptions placement;
  placement.clearance = 0.04;
  struct Variant {
    const char* name;
    bool where_it_arrived, points_around;
  };
  const Variant variants[] = {
      {"on the whole change", false, false}, {"the arrived part's points", true, false}, {"around it", true, true}};
  struct Count {
    int shown = 0, placed_on_object = 0, points = 0, points_on_object = 0, object_points = 0;
  };
  std::array<Count, std::size(variants)> count{};
  for (uint64_t seed = 640; seed < 646; ++seed) {
    LoadedScene scene = RandomScene(setup.base, setup.library, seed, placement);
    SceneRenderer renderer(scene, setup.head);
    for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
      for (size_t v = 0; v < count.size(); ++v) {
        SimHead actuator(setup.head.model, q);
        SimCameras cameras(renderer, actuator);
        SimTeacher teacher(scene, renderer, setup.head, actuator, scene.scene.objects[i].name, seed * 10 + i);
        LearningOptions options;
        options.show_where_it_arrived = variants[v].where_it_arrived;
        options.show_points_around = variants[v].points_around;
        LearningSession session(setup.head, actuator, cameras, teacher, options);
        if (session.Step()->step == LearningStep::kHypotheses && session.FindByMotion()) {
          const auto s = session.Snapshot();
          Count& c = count[v];
          ++c.shown;
          c.placed_on_object += ProjectsOnto(renderer, setup.head, q, i, s->target, 2);
          // The shown object's hypothesis against the object's pixels after the move.
          const cv::Mat ids = cameras.LastRender().cameras[Index(CameraId::kPeripheralLeft)].ids;
          const auto on = [&](size_t k) { return test::IdAt(ids, s->peripheral.left_px[k]) == ObjectId(i); };
          for (int k : s->hypotheses.back().points) c.points_on_object += on(static_cast<size_t>(k));
          c.points += static_cast<int>(s->hypotheses.back().points.size());
          for (size_t k = 0; k < s->peripheral.left_px.size(); ++k) c.object_points += on(k);
        }
        if (teacher.Moves().empty()) continue;
        scene.scene.objects[i] = teacher.Moves().back().before;  // each object from the same scene
        renderer.UpdateObjectPoses(scene);
      }
    }
  }
  for (size_t v = 0; v < count.size(); ++v) {
    const Count& c = count[v];
    std::printf(
        "[ measured ] %s: %d of %d shown objects placed on themselves (within 2 px of their pixels); hypothesis "
        "points %d, on the object %d, of the object's %d peripheral points\n",
        variants[v].name, c.placed_on_object, c.shown, c.points, c.points_on_object, c.object_points);
  }
  const Count &whole = count[0], &arrived = count[1], &around = count[2];
  ASSERT_GE(around.shown, 25);
  EXPECT_GE(around.placed_on_object, 0.9 * around.shown);
  EXPECT_GE(around.placed_on_object, whole.placed_on_object + around.shown / 10);
  EXPECT_EQ(around.placed_on_object, arrived.placed_on_object) << "the points around do not move the place";
  // Around the place the hypothesis holds more of the object's points, and stays on it.
  EXPECT_GE(around.points_on_object, 1.3 * arrived.points_on_object);
  EXPECT_GE(around.points_on_object, 0.9 * around.points);
}

TEST(ShowingObjects, NothingMovedIsNothingFound) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  LoadedScene scene = RandomScene(setup.base, setup.library, 630);
  SceneRenderer renderer(scene, setup.head);
  SimHead actuator(setup.head.model, setup.base.joints);
  SimCameras cameras(renderer, actuator);
  struct Idle : Teacher {
    TeacherReply Move(const TeacherRequest&) override { return {true, "", "did nothing"}; }
  } idle;
  LearningSession session(setup.head, actuator, cameras, idle, {});
  ASSERT_EQ(session.Step()->step, LearningStep::kHypotheses);
  EXPECT_FALSE(session.FindByMotion());
  const auto s = session.Snapshot();
  EXPECT_EQ(s->step, LearningStep::kHypotheses) << "the session goes on with the hypotheses it has";
  EXPECT_NE(s->message.find("nothing that moved"), std::string::npos) << s->message;
  EXPECT_FALSE(s->hypotheses.empty());
  // Not in the hypotheses step: refused.
  ASSERT_EQ(session.Step()->step, LearningStep::kReady);
  EXPECT_FALSE(session.FindByMotion());
}

TEST(ShowingObjects, ATeacherWhoCannotMoveOrAHeadThatMovedStopsWithTheReason) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  LoadedScene scene = RandomScene(setup.base, setup.library, 631);
  SceneRenderer renderer(scene, setup.head);
  {
    SimHead actuator(setup.head.model, setup.base.joints);
    SimCameras cameras(renderer, actuator);
    struct Stuck : Teacher {
      TeacherReply Move(const TeacherRequest&) override { return {false, "the object is glued down", ""}; }
    } stuck;
    LearningSession session(setup.head, actuator, cameras, stuck, {});
    ASSERT_EQ(session.Step()->step, LearningStep::kHypotheses);
    EXPECT_FALSE(session.FindByMotion());
    EXPECT_EQ(session.Snapshot()->step, LearningStep::kFailed);
    EXPECT_NE(session.Snapshot()->error.find("glued down"), std::string::npos) << session.Snapshot()->error;
  }
  {
    // Cameras whose joint state after the first grab is off by 0.01 rad: the views cannot be compared.
    SimHead actuator(setup.head.model, setup.base.joints);
    SimCameras inner(renderer, actuator);
    struct Jittering : FrameSource {
      FrameSource& inner;
      int grabs = 0;
      explicit Jittering(FrameSource& f) : inner(f) {}
      FrameResult Grab() override {
        FrameResult r = inner.Grab();
        if (grabs++ > 0) r.frames.joints[0] += 0.01;
        return r;
      }
    } cameras(inner);
    SimTeacher teacher(scene, renderer, setup.head, actuator, scene.scene.objects[0].name, 1);
    LearningSession session(setup.head, actuator, cameras, teacher, {});
    ASSERT_EQ(session.Step()->step, LearningStep::kHypotheses);
    EXPECT_FALSE(session.FindByMotion());
    EXPECT_EQ(session.Snapshot()->step, LearningStep::kFailed);
    EXPECT_NE(session.Snapshot()->error.find("cannot be compared"), std::string::npos) << session.Snapshot()->error;
  }
}

}  // namespace
}  // namespace saccade::sim
