// Validation on simulated YCB scenes, scored against the simulator's ground truth: a peripheral
// hypothesis, a saccade to it, a push by the simulated teacher, the peripheral RBMF, a saccade to
// where the object went, and the foveal RBMF and SFF. Needs an X display and the YCB data.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <set>

#include "devices/sim/random_scene.h"
#include "devices/sim/renderer.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/teacher.h"
#include "engine/geometry/stereo.h"
#include "engine/hypotheses/perception.h"
#include "engine/session/learning.h"
#include "engine/session/look.h"
#include "engine/util/data_dir.h"
#include "engine/validation/validation.h"
#include "tests/support/test_data.h"
#include "tests/support/ycb_scenes.h"

namespace saccade::sim {
namespace {
namespace fs = std::filesystem;

struct Score {
  int pushes = 0, validated = 0, confirmed = 0, correct = 0;
  void Add(const ValidationReport& r, const FeatureCloud& before, const cv::Mat& ids_before, uint16_t object) {
    ++pushes;
    if (!r.validated) return;
    ++validated;
    for (const auto& m : r.confirmed) {
      ++confirmed;
      correct += test::IdAt(ids_before, before.image[static_cast<size_t>(m.before)]) == object;
    }
  }
  double Precision() const { return confirmed ? static_cast<double>(correct) / confirmed : 0; }
  void Print(const char* name) const {
    std::printf(
        "[ measured ] %-14s validated %d of %d pushes; confirmed features %d, %.1f %% on the pushed object "
        "(mean %.1f per push)\n",
        name, validated, pushes, confirmed, 100 * Precision(), static_cast<double>(confirmed) / std::max(1, validated));
  }
};

/// The stereo cloud of the foveal or the peripheral pair of a render, at its joint state.
FeatureCloud PairCloud(const Head& head, const RenderedFrames& f, bool foveal, const PerceptionOptions& perception) {
  const CameraId l = foveal ? CameraId::kFovealLeft : CameraId::kPeripheralLeft;
  const CameraId r = foveal ? CameraId::kFovealRight : CameraId::kPeripheralRight;
  return FeatureCloud::FromStereo(ComputeStereoCloud(f.cameras[static_cast<size_t>(Index(l))].color,
                                                     f.cameras[static_cast<size_t>(Index(r))].color,
                                                     HeadStereo(head, f.joints, foveal), perception));
}

/// A random arrangement of the YCB objects on the simulated head at its initial posture: its first
/// render and the peripheral perception of it (the hypotheses the session starts from).
struct FirstView {
  LoadedScene scene;
  SceneRenderer renderer;
  SimHead actuator;
  SimCameras cameras;
  bool grabbed;
  RenderedFrames start;
  PeripheralPerception perceived;
  FirstView(const test::YcbScenes& setup, uint64_t seed, const PerceptionOptions& perception)
      : scene(RandomScene(setup.base, setup.library, seed)),
        renderer(scene, setup.head),
        actuator(setup.head.model, setup.base.joints),
        cameras(renderer, actuator),
        grabbed(cameras.Grab().ok),
        start(cameras.LastRender()),
        perceived(PerceivePeripheral(Left().color, start.cameras[Index(CameraId::kPeripheralRight)].color,
                                     HeadStereo(setup.head, start.joints, false), perception)) {}
  const CameraRender& Left() const { return start.cameras[Index(CameraId::kPeripheralLeft)]; }
};

TEST(ValidationOnSimulatedYcbScenes, ValidatedPushesConfirmPreciseFeaturesAndStillScenesAreNotValidated) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const Head& head = setup.head;
  const PerceptionOptions perception;
  const ValidationOptions validation;
  const ValidationOptions peripheral_rbmf = PeripheralRbmfOptions(LearningOptions{});
  Score peripheral, foveal_rbmf, foveal_sff;
  int still_validated = 0, still_trials = 0;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    FirstView v(setup, 300 + seed, perception);
    ASSERT_TRUE(v.grabbed);
    const auto& pl = v.Left();
    const PeripheralPerception& p = v.perceived;
    // The largest hypothesis whose majority is an object.
    const Hypothesis* chosen = nullptr;
    uint16_t object = 0;
    for (const Hypothesis& h : p.hypotheses.hypotheses) {
      const uint16_t majority = test::MajorityId(
          pl.ids, h.points, [&](int i) { return p.cloud.stereo.matches[static_cast<size_t>(i)].left_px; });
      if (majority > kIdBackground && (!chosen || h.points.size() > chosen->points.size())) {
        chosen = &h;
        object = majority;
      }
    }
    if (!chosen) continue;
    const FeatureCloud peripheral_before = FeatureCloud::FromStereo(p.cloud);
    // Saccade, foveal cloud before the push.
    const LookReport look = LookAt(head, v.actuator, v.cameras, chosen->centroid);
    ASSERT_TRUE(look.ok) << look.error;
    const RenderedFrames at_object = v.cameras.LastRender();
    const JointState q1 = v.actuator.State();
    const FeatureCloud foveal_before = PairCloud(head, at_object, true, perception);
    std::vector<int> all_foveal(foveal_before.size());
    for (size_t i = 0; i < all_foveal.size(); ++i) all_foveal[i] = static_cast<int>(i);

    // A "push" in which nothing moved is not validated (peripheral RBMF and foveal SFF).
    {
      ++still_trials;
      still_validated +=
          ValidateHypothesis(peripheral_before, chosen->points, PairCloud(head, at_object, false, perception),
                             ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), peripheral_rbmf)
              .validated;
      ++still_trials;
      still_validated += ValidateHypothesis(foveal_before, all_foveal, foveal_before, ValidationFilter::kStaticFeature,
                                            Isometry3d::Identity(), validation)
                             .validated;
    }

    // The teacher pushes the object.
    const Eigen::Vector3d viewer = head.WorldFromCamera(CameraId::kPeripheralLeft, q1).translation();
    const TeacherMove move = PlanTeacherMove(v.scene, v.scene.scene.objects[object - 2].name, seed, viewer);
    ASSERT_TRUE(move.ok) << move.error;
    ApplyTeacherMove(v.scene, move);
    v.renderer.UpdateObjectPoses(v.scene);
    ASSERT_TRUE(v.cameras.Grab().ok);
    const RenderedFrames pushed = v.cameras.LastRender();
    const ValidationReport rp =
        ValidateHypothesis(peripheral_before, chosen->points, PairCloud(head, pushed, false, perception),
                           ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), peripheral_rbmf);
    peripheral.Add(rp, peripheral_before, pl.ids, object);
    std::printf("[ push ] scene %d object %d: hypothesis %zu points, %d matched, %s %s\n", static_cast<int>(300 + seed),
                object, chosen->points.size(), rp.matched,
                rp.validated ? "validated" : "not validated:", rp.reason.c_str());
    if (!rp.validated) continue;
    // Saccade to where the object went, foveal cloud after the push.
    const Isometry3d world_from_fovea_before = head.WorldFromCamera(CameraId::kFovealLeft, q1);
    const LookReport again = LookAt(head, v.actuator, v.cameras, rp.motion * chosen->centroid);
    ASSERT_TRUE(again.ok) << again.error;
    const JointState q2 = v.actuator.State();
    const RenderedFrames at_moved = v.cameras.LastRender();
    const FeatureCloud foveal_after = PairCloud(head, at_moved, true, perception);
    const Isometry3d after_from_before =
        head.WorldFromCamera(CameraId::kFovealLeft, q2).inverse() * world_from_fovea_before;
    const auto& fovea_ids = at_object.cameras[Index(CameraId::kFovealLeft)].ids;
    foveal_rbmf.Add(ValidateHypothesis(foveal_before, all_foveal, foveal_after, ValidationFilter::kRigidBodyMotion,
                                       after_from_before, validation),
                    foveal_before, fovea_ids, object);
    foveal_sff.Add(ValidateHypothesis(foveal_before, all_foveal, foveal_after, ValidationFilter::kStaticFeature,
                                      after_from_before, validation),
                   foveal_before, fovea_ids, object);
  }
  peripheral.Print("peripheral");
  foveal_rbmf.Print("foveal RBMF");
  foveal_sff.Print("foveal SFF");
  std::printf("[ measured ] pushes in which nothing moved, validated: %d of %d\n", still_validated, still_trials);
  // The confirmed features are precise: RBMF >= 99 %, SFF >= 95 %. How many pushes the peripheral
  // view validates by itself is measured over more hypotheses in the test below.
  EXPECT_GE(peripheral.pushes, 10);
  EXPECT_GE(peripheral.validated, 3);
  EXPECT_GE(peripheral.Precision(), 0.99);
  EXPECT_GE(foveal_rbmf.validated, 3);
  EXPECT_GE(foveal_rbmf.Precision(), 0.99);
  EXPECT_GE(foveal_sff.Precision(), 0.95);
  EXPECT_EQ(still_validated, 0);
}

TEST(ValidationOnSimulatedYcbScenes, AHypothesisSpanningTwoObjectsKeepsOnlyTheFeaturesOfTheOneThatMoved) {
  // The head looks between two neighbouring objects; the hypothesis is the whole foveal cloud
  // (both objects and the table) or, in the peripheral view, the union of a hypothesis of each.
  // The teacher moves one of them: the RBMF confirms its features and none of the other's.
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const Head& head = setup.head;
  const PerceptionOptions perception;
  const ValidationOptions peripheral_options = PeripheralRbmfOptions(LearningOptions{});  // the session's
  int foveal_trials = 0, foveal_validated = 0, peripheral_trials = 0, peripheral_validated = 0;
  int confirmed = 0, on_moved = 0, on_other = 0;
  for (uint64_t seed = 300; seed < 324; ++seed) {
    FirstView v(setup, seed, perception);
    ASSERT_TRUE(v.grabbed);
    const auto& pl = v.Left();
    const PeripheralPerception& p = v.perceived;
    // The two largest hypotheses on two different objects.
    std::vector<std::pair<const Hypothesis*, uint16_t>> on_objects;
    for (const Hypothesis& h : p.hypotheses.hypotheses) {
      const uint16_t majority = test::MajorityId(
          pl.ids, h.points, [&](int i) { return p.cloud.stereo.matches[static_cast<size_t>(i)].left_px; });
      bool seen = false;
      for (const auto& [hh, o] : on_objects) seen = seen || o == majority;
      if (majority > kIdBackground && !seen) on_objects.emplace_back(&h, majority);
    }
    if (on_objects.size() < 2) continue;
    auto [h1, moved] = on_objects[0];
    auto [h2, other] = on_objects[1];
    if ((h1->centroid - h2->centroid).norm() > 0.25) continue;  // not both in the foveal view
    // Look between them.
    const LookReport look = LookAt(head, v.actuator, v.cameras, 0.5 * (h1->centroid + h2->centroid));
    if (!look.ok) continue;
    const RenderedFrames before = v.cameras.LastRender();
    const FeatureCloud foveal_before = PairCloud(head, before, true, perception),
                       peripheral_before = PairCloud(head, before, false, perception);
    // The teacher moves the one with more foveal features (a plain object gives nothing to match).
    int count_first = 0, count_second = 0;
    for (const auto& px : foveal_before.image) {
      count_first += test::IdAt(before.cameras[Index(CameraId::kFovealLeft)].ids, px) == moved;
      count_second += test::IdAt(before.cameras[Index(CameraId::kFovealLeft)].ids, px) == other;
    }
    if (count_second > count_first) {
      std::swap(moved, other);
      std::swap(h1, h2);
    }
    // The peripheral hypothesis in this view: the points near either hypothesis's points.
    std::vector<int> both;
    for (size_t i = 0; i < peripheral_before.size(); ++i) {
      for (const Hypothesis* h : {h1, h2}) {
        bool near = false;
        for (int j : h->points)
          near = near ||
                 (peripheral_before.world[i] - p.cloud.stereo.matches[static_cast<size_t>(j)].point_in_world).norm() <
                     0.015;
        if (near) {
          both.push_back(static_cast<int>(i));
          break;
        }
      }
    }
    const Eigen::Vector3d viewer = head.WorldFromCamera(CameraId::kPeripheralLeft, before.joints).translation();
    const TeacherMove move = PlanTeacherMove(v.scene, v.scene.scene.objects[moved - 2].name, seed, viewer);
    if (!move.ok) continue;
    ApplyTeacherMove(v.scene, move);
    v.renderer.UpdateObjectPoses(v.scene);
    ASSERT_TRUE(v.cameras.Grab().ok);
    const RenderedFrames after = v.cameras.LastRender();
    std::vector<int> all(foveal_before.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    struct Case {
      const FeatureCloud& cloud;
      const std::vector<int>& hypothesis;
      CameraId camera;
      const ValidationOptions& options;
      int* trials;
      int* validated;
    };
    const ValidationOptions foveal_options;
    for (const Case& c :
         {Case{foveal_before, all, CameraId::kFovealLeft, foveal_options, &foveal_trials, &foveal_validated},
          Case{peripheral_before, both, CameraId::kPeripheralLeft, peripheral_options, &peripheral_trials,
               &peripheral_validated}}) {
      const CameraRender& truth = before.cameras[static_cast<size_t>(Index(c.camera))];
      // The hypothesis really spans both objects.
      int first = 0, second = 0;
      for (int i : c.hypothesis) {
        first += test::IdAt(truth.ids, c.cloud.image[static_cast<size_t>(i)]) == moved;
        second += test::IdAt(truth.ids, c.cloud.image[static_cast<size_t>(i)]) == other;
      }
      if (first < 3 || second < 3) continue;
      ++*c.trials;
      const ValidationReport r = ValidateHypothesis(
          c.cloud, c.hypothesis, PairCloud(head, after, c.camera == CameraId::kFovealLeft, perception),
          ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), c.options);
      if (!r.validated) continue;
      ++*c.validated;
      const Isometry3d camera_from_world = head.WorldFromCamera(c.camera, before.joints).inverse();
      for (const auto& m : r.confirmed) {
        const auto i = static_cast<size_t>(m.before);
        ++confirmed;
        const bool a = test::OnObject(truth, camera_from_world, c.cloud.image[i], c.cloud.world[i], moved, 0.02);
        on_moved += a;
        // (a feature where the two objects meet can be on both)
        on_other += !a && test::OnObject(truth, camera_from_world, c.cloud.image[i], c.cloud.world[i], other, 0.02);
      }
    }
  }
  std::printf(
      "[ measured ] hypotheses over two objects: foveal %d validated of %d, peripheral %d of %d; %d confirmed "
      "features, %d on the moved object, %d on the other\n",
      foveal_validated, foveal_trials, peripheral_validated, peripheral_trials, confirmed, on_moved, on_other);
  EXPECT_GE(foveal_trials, 5);
  EXPECT_GE(foveal_validated, foveal_trials - 2);
  EXPECT_GE(confirmed, 50);
  EXPECT_EQ(on_other, 0) << "features of the object that did not move were confirmed";
  EXPECT_GE(on_moved, 0.99 * confirmed);
}

/// The world motion of a teacher's move: the object's pose on the table after it, from before it.
Isometry3d TrueMotion(const TeacherMove& move) {
  auto pose = [](const SceneObject& o) {
    Isometry3d t = Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(o.x, o.y, 0);
    t.linear() = Eigen::AngleAxisd(o.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return t;
  };
  return pose(move.after) * pose(move.before).inverse();
}

TEST(ValidationOnSimulatedYcbScenes, ThePeripheralRbmfValidatesMostPushesWithTheTrueMotion) {
  // Every peripheral hypothesis on an object, in 40 random scenes, pushed once by the teacher (the
  // others stay), is validated by the peripheral RBMF as the session configures it. At a metre a
  // hypothesis has a few features, and only some are found again after the push: the least
  // support is what decides how many moves the peripheral view follows by itself, and each
  // validation must still find the object's true motion, with its features.
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const Head& head = setup.head;
  const PerceptionOptions perception;
  const ValidationOptions options = PeripheralRbmfOptions(LearningOptions{});
  int pushes = 0, validated = 0, wrong_motion = 0, confirmed = 0, on_object = 0, still_validated = 0;
  int hypothesis_points = 0, found_again = 0;  // the points that the push left a point of the cloud near
  // Pushes, and those validated, by how many of the hypothesis's points the push left a point of
  // the cloud near: 0-2, 3, 4-5, 6-7, 8 or more.
  std::array<int, 5> pushes_by_found{}, validated_by_found{};
  auto FoundBin = [](int n) { return n < 3 ? 0 : n < 4 ? 1 : n < 6 ? 2 : n < 8 ? 3 : 4; };
  for (uint64_t seed = 500; seed < 540; ++seed) {
    FirstView v(setup, seed, perception);
    ASSERT_TRUE(v.grabbed);
    const auto& pl = v.Left();
    const PeripheralPerception& p = v.perceived;
    const FeatureCloud before = FeatureCloud::FromStereo(p.cloud);
    // Nothing moved: the same view (the simulator's noise is a function of the scene and the posture).
    const FeatureCloud still = PairCloud(head, v.start, false, perception);
    const Eigen::Vector3d viewer = head.WorldFromCamera(CameraId::kPeripheralLeft, v.start.joints).translation();
    std::set<uint16_t> pushed;
    for (const Hypothesis& h : p.hypotheses.hypotheses) {
      const uint16_t object = test::MajorityId(
          pl.ids, h.points, [&](int i) { return p.cloud.stereo.matches[static_cast<size_t>(i)].left_px; });
      if (object <= kIdBackground || !pushed.insert(object).second) continue;  // the first hypothesis of each
      LoadedScene moved = v.scene;
      const TeacherMove move = PlanTeacherMove(moved, moved.scene.objects[object - 2].name, seed, viewer);
      if (!move.ok) continue;
      ApplyTeacherMove(moved, move);
      v.renderer.UpdateObjectPoses(moved);
      ASSERT_TRUE(v.cameras.Grab().ok);
      const FeatureCloud after = PairCloud(head, v.cameras.LastRender(), false, perception);
      v.renderer.UpdateObjectPoses(v.scene);
      const Isometry3d truth = TrueMotion(move);
      int found = 0;
      for (int i : h.points) {
        const Eigen::Vector3d there = truth * before.world[static_cast<size_t>(i)];
        found += std::any_of(after.world.begin(), after.world.end(),
                             [&](const Eigen::Vector3d& x) { return (x - there).norm() < 0.01; });
      }
      found_again += found;
      hypothesis_points += static_cast<int>(h.points.size());
      ++pushes;
      ++pushes_by_found[static_cast<size_t>(FoundBin(found))];
      still_validated += ValidateHypothesis(before, h.points, still, ValidationFilter::kRigidBodyMotion,
                                            Isometry3d::Identity(), options)
                             .validated;
      const ValidationReport r = ValidateHypothesis(before, h.points, after, ValidationFilter::kRigidBodyMotion,
                                                    Isometry3d::Identity(), options);
      if (!r.validated) continue;
      ++validated;
      ++validated_by_found[static_cast<size_t>(FoundBin(found))];
      wrong_motion += (r.motion * h.centroid - truth * h.centroid).norm() > 0.03;
      for (const auto& m : r.confirmed) {
        ++confirmed;
        on_object += test::IdAt(pl.ids, before.image[static_cast<size_t>(m.before)]) == object;
      }
    }
  }
  std::printf(
      "[ measured ] peripheral RBMF: %d of %d pushes validated (%.0f %%), %d with a motion more than 3 cm off; "
      "confirmed %d, %.1f %% on the object; still scenes validated %d\n",
      validated, pushes, 100.0 * validated / std::max(1, pushes), wrong_motion, confirmed,
      100.0 * on_object / std::max(1, confirmed), still_validated);
  std::printf("[ measured ] hypothesis points %d, a point within 1 cm of where the push put them %d (%.0f %%)\n",
              hypothesis_points, found_again, 100.0 * found_again / std::max(1, hypothesis_points));
  std::printf(
      "[ measured ] validated by the hypothesis's points found again there: 0-2 %d of %d, 3 %d of %d, 4-5 %d of %d, "
      "6-7 %d of %d, 8 or more %d of %d\n",
      validated_by_found[0], pushes_by_found[0], validated_by_found[1], pushes_by_found[1], validated_by_found[2],
      pushes_by_found[2], validated_by_found[3], pushes_by_found[3], validated_by_found[4], pushes_by_found[4]);
  EXPECT_GE(pushes, 80);
  // 65 % with the session's least support of 4 (52 % when the features whose candidate found the
  // motion are confirmed only if guided matching under it matches them again).
  EXPECT_GE(validated, 0.6 * pushes);
  EXPECT_EQ(wrong_motion, 0);
  EXPECT_GE(on_object, 0.99 * confirmed);
  EXPECT_EQ(still_validated, 0);
  // What the filter misses is what the view lost: a push that leaves 8 or more of the hypothesis's
  // points where the object went is validated (nearly) always; one that leaves fewer than 3 has
  // no three of its own features to find the motion from, and is never validated by others.
  EXPECT_GE(pushes_by_found[4], 20);
  EXPECT_GE(validated_by_found[4], 0.95 * pushes_by_found[4]);
  EXPECT_EQ(validated_by_found[0], 0);
}

}  // namespace
}  // namespace saccade::sim
