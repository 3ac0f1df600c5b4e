// The part of a plain object's segment that moved with the teacher's move
// (engine/hypotheses/moved_segment.h), scored against the simulator's id pass, which the engine
// never sees: the experiment's 20 YCB objects in random sets of five, 4 cm apart, the head looking
// at each plain one in turn, which is then moved 3-10 cm across the line of sight and turned by up
// to 20 degrees; and that part carried into the left peripheral image (the object's peripheral view,
// LearningOptions::peripheral_segments). Needs an X display and the YCB data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "devices/sim/random_scene.h"
#include "devices/sim/renderer.h"
#include "engine/geometry/stereo.h"
#include "engine/hypotheses/moved_segment.h"
#include "engine/hypotheses/parallax.h"
#include "engine/session/object_views.h"
#include "tests/support/aim.h"
#include "tests/support/test_data.h"
#include "tests/support/ycb_scenes.h"

namespace saccade::sim {
namespace {

/// Pixels of masks against the object's true pixels, summed over the moves.
struct PixelScore {
  double on = 0, area = 0, truth = 0;
  void Add(const cv::Mat& mask, const cv::Mat& object) {
    on += cv::countNonZero(mask & object);
    area += cv::countNonZero(mask);
    truth += cv::countNonZero(object);
  }
  double Precision() const { return area > 0 ? on / area : 0; }
  double Recall() const { return truth > 0 ? on / truth : 0; }
};

/// The object's pixel nearest the centroid of its pixels (a curved banana's centre is off it).
cv::Point PixelNearestCentroid(const cv::Mat& object) {
  const cv::Moments m = cv::moments(object, true);
  const cv::Point2f c(static_cast<float>(m.m10 / m.m00), static_cast<float>(m.m01 / m.m00));
  std::vector<cv::Point> on;
  cv::findNonZero(object, on);
  return *std::min_element(on.begin(), on.end(), [&](const cv::Point& a, const cv::Point& b) {
    return cv::norm(cv::Point2f(a) - c) < cv::norm(cv::Point2f(b) - c);
  });
}

/// The teacher's move of object `i`: 3-10 cm across the line of sight `sight`, turned by up to 20
/// degrees, onto a free place; false when no such place was found.
bool MoveAcross(LoadedScene* scene, size_t i, const Eigen::Vector3d& sight, std::mt19937_64& rng) {
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(sight).normalized();
  std::uniform_real_distribution<double> distance(0.03, 0.10), turn(-0.35, 0.35), side(-1, 1);
  for (int attempt = 0; attempt < 20; ++attempt) {
    LoadedScene moved = *scene;
    const double d = distance(rng) * (side(rng) < 0 ? -1 : 1);
    moved.scene.objects[i].x += d * across.x();
    moved.scene.objects[i].y += d * across.y();
    moved.scene.objects[i].yaw += turn(rng);
    if (moved.GeometryProblem().empty()) {
      *scene = std::move(moved);
      return true;
    }
  }
  return false;
}

TEST(MovedSegmentOnSimulatedYcbScenes, ThePartThatMovedIsThePlainObjectWithoutItsNeighbours) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  test::YcbScenes setup(ycb);
  const std::vector<std::string> names = {
      "002_master_chef_can", "003_cracker_box",   "004_sugar_box",   "005_tomato_soup_can",
      "006_mustard_bottle",  "007_tuna_fish_can", "008_pudding_box", "009_gelatin_box",
      "010_potted_meat_can", "011_banana",        "016_pear",        "019_pitcher_base",
      "021_bleach_cleanser", "022_windex_bottle", "024_bowl",        "025_mug",
      "026_sponge",          "035_power_drill",   "036_wood_block",  "077_rubiks_cube"};
  const std::vector<std::string> plain = {"011_banana", "016_pear",   "019_pitcher_base", "024_bowl",
                                          "025_mug",    "026_sponge", "036_wood_block"};
  const MeshLibrary library(test::YcbReferences(names));
  RandomSceneOptions placement;
  placement.objects = 5;
  placement.clearance = 0.04;  // as the experiment places them
  const PlaneModel table;      // the table top is the world's z = 0
  PixelScore segments, changed, moved, peripheral;
  int moves = 0, found = 0, found_unmoved = 0, carried_found = 0;
  std::mt19937_64 rng(7);
  MovedSegmentOptions changed_only;
  changed_only.complete = false;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    LoadedScene scene = RandomScene(setup.base, library, seed, placement);
    SceneRenderer renderer(scene, setup.head);
    for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
      const SceneObject o = scene.scene.objects[i];
      if (std::none_of(plain.begin(), plain.end(), [&](const auto& p) { return o.mesh.find(p) != std::string::npos; }))
        continue;
      const Eigen::Vector3d foot(o.x, o.y, 0.02);
      const JointState q = test::AimFovealAt(setup.head, setup.base.joints, foot);
      const RenderedFrames before = renderer.Render(q, true);
      const auto& left = before.cameras[Index(CameraId::kFovealLeft)];
      const auto& right = before.cameras[Index(CameraId::kFovealRight)];
      const cv::Mat object = left.ids == static_cast<uint16_t>(i + 2);
      if (cv::countNonZero(object) < 500) continue;  // hidden behind another object
      const StereoGeometry g = HeadStereo(setup.head, q, true);
      const cv::Point fixation = PixelNearestCentroid(object);
      const Eigen::Vector3d looked =
          g.world_from_left * g.left.Unproject({fixation.x, fixation.y}, left.depth.at<float>(fixation));
      const ParallaxSegment segment = SegmentAbovePlane(left.color, right.color, g, table, looked, {});
      if (!segment.found) continue;
      // Nothing moved (a new frame, new camera noise): no part of the segment moved.
      const cv::Mat again = renderer.Render(q, false).cameras[Index(CameraId::kFovealLeft)].color;
      found_unmoved += MovedPartOfSegment(segment.mask, left.color, again, {}).found;
      if (!MoveAcross(&scene, i, foot - g.world_from_left.translation(), rng)) continue;
      renderer.UpdateObjectPoses(scene);
      const cv::Mat after = renderer.Render(q, false).cameras[Index(CameraId::kFovealLeft)].color;
      const MovedSegment part = MovedPartOfSegment(segment.mask, left.color, after, {});
      const MovedSegment crescent = MovedPartOfSegment(segment.mask, left.color, after, changed_only);
      ++moves;
      segments.Add(segment.mask, object);
      if (crescent.found) changed.Add(crescent.mask, object);
      if (part.found) {
        ++found;
        moved.Add(part.mask, object);
        const cv::Mat carried = CarryMask(part.mask, g, HeadStereo(setup.head, q, false), table.normal, looked);
        const cv::Mat peripheral_object =
            before.cameras[Index(CameraId::kPeripheralLeft)].ids == static_cast<uint16_t>(i + 2);
        if (!carried.empty()) peripheral.Add(carried, peripheral_object);
        carried_found += !carried.empty();
      }
      std::printf("seed %2llu %-26s segment %3.0f %% on the object; %3.0f %% of it changed; the part that moved: %s\n",
                  static_cast<unsigned long long>(seed), o.mesh.c_str(),
                  100.0 * cv::countNonZero(segment.mask & object) / segment.area, 100 * part.moved,
                  part.found ? (std::to_string(100 * cv::countNonZero(part.mask & object) / part.area) + " % on it, " +
                                std::to_string(100 * cv::countNonZero(part.mask & object) / cv::countNonZero(object)) +
                                " % of it")
                                   .c_str()
                             : part.reason.c_str());
    }
  }
  std::printf(
      "[ measured ] %d moves of plain objects, pixels on the object / of the object: the segment %.1f / %.1f %%; its "
      "changed pixels %.1f / %.1f %%; the part that moved %.1f / %.1f %% (found at %d moves; found when nothing "
      "moved: %d); carried into the peripheral image %.1f / %.1f %% (at %d moves)\n",
      moves, 100 * segments.Precision(), 100 * segments.Recall(), 100 * changed.Precision(), 100 * changed.Recall(),
      100 * moved.Precision(), 100 * moved.Recall(), found, found_unmoved, 100 * peripheral.Precision(),
      100 * peripheral.Recall(), carried_found);
  // Measured: 34 moves; the segment 78.5 / 91.6 %, its changed pixels 90.2 / 73.8 %, the part
  // that moved 92.8 / 86.5 %, found at every move, never when nothing moved; carried into the
  // peripheral image 90.5 / 73.4 % (the fovea sees part of a large object only).
  EXPECT_GE(moves, 30);
  EXPECT_GE(found, 0.9 * moves);
  EXPECT_EQ(found_unmoved, 0);
  EXPECT_GE(moved.Precision(), 0.9);
  EXPECT_GE(moved.Precision(), segments.Precision() + 0.1) << "the neighbours the segment joined stay out";
  EXPECT_GE(moved.Recall(), 0.8) << "the unchanged middle of the object joins by its colour";
  EXPECT_GE(moved.Recall(), changed.Recall() + 0.05);
  EXPECT_EQ(carried_found, found) << "every moved part is carried into the peripheral image";
  EXPECT_GE(peripheral.Precision(), 0.85) << "the upright plane through the fixation places the part on the object";
  EXPECT_GE(peripheral.Recall(), 0.6);
}

}  // namespace
}  // namespace saccade::sim
