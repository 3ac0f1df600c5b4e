// The plane-plus-parallax segment of the object where the head looks, scored against the
// simulator's id pass (which the engine never sees): plain objects (banana, pear, sponge, a wood
// block on the wooden table) and textured ones, each framed by both foveal cameras in random
// scenes. Needs an X display and the YCB data.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <opencv2/imgproc.hpp>

#include "devices/sim/random_scene.h"
#include "devices/sim/renderer.h"
#include "engine/geometry/stereo.h"
#include "engine/hypotheses/parallax.h"
#include "tests/support/aim.h"
#include "tests/support/test_data.h"
#include "tests/support/ycb_scenes.h"

namespace saccade::sim {
namespace {

double IntersectionOverUnion(const cv::Mat& a, const cv::Mat& b) {
  const int inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? static_cast<double>(inter) / uni : 0.0;
}

TEST(ParallaxOnSimulatedYcbScenes, SegmentsPlainAndTexturedObjectsWhereTheHeadLooks) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  test::YcbScenes setup(ycb);
  const std::vector<std::string> names = {"011_banana",     "016_pear", "026_sponge",
                                          "036_wood_block", "025_mug",  "003_cracker_box"};
  const std::vector<std::string> refs = test::YcbReferences(names);
  const MeshLibrary library(refs);
  RandomSceneOptions placement;
  placement.objects = static_cast<int>(refs.size());
  const PlaneModel table;  // the table top is the world's z = 0
  int scored = 0;
  std::vector<double> ious;
  std::map<std::string, double> worst;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const LoadedScene scene = RandomScene(setup.base, library, seed, placement);
    SceneRenderer renderer(scene, setup.head);
    for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
      const SceneObject& o = scene.scene.objects[i];
      const Eigen::Vector3d at(o.x, o.y, 0.02);
      const JointState q = test::AimFovealAt(setup.head, setup.base.joints, at);
      const RenderedFrames frames = renderer.Render(q, true);
      const auto& fl = frames.cameras[Index(CameraId::kFovealLeft)];
      const auto& fr = frames.cameras[Index(CameraId::kFovealRight)];
      const StereoGeometry g = HeadStereo(setup.head, q, true);
      const cv::Mat truth = fl.ids == static_cast<uint16_t>(i + 2);
      // The head looks at the object's pixel nearest its pixels' centroid (a curved banana's
      // centre is off it), at the depth the simulator rendered there.
      const cv::Moments m = cv::moments(truth, true);
      if (m.m00 < 500) continue;  // hidden behind another object
      const cv::Point2f centroid(static_cast<float>(m.m10 / m.m00), static_cast<float>(m.m01 / m.m00));
      std::vector<cv::Point> on;
      cv::findNonZero(truth, on);
      const cv::Point fixation = *std::min_element(on.begin(), on.end(), [&](const cv::Point& a, const cv::Point& b) {
        return cv::norm(cv::Point2f(a) - centroid) < cv::norm(cv::Point2f(b) - centroid);
      });
      const float depth = fl.depth.at<float>(fixation);
      ASSERT_GT(depth, 0);
      const Eigen::Vector3d looked = g.world_from_left * g.left.Unproject({fixation.x, fixation.y}, depth);
      const ParallaxSegment seg = SegmentAbovePlane(fl.color, fr.color, g, table, looked, {});
      const double iou = seg.found ? IntersectionOverUnion(seg.mask, truth) : 0.0;
      std::printf("seed %llu %-16s found %d iou %.2f area %d truth %d off-plane %.2f %s\n",
                  static_cast<unsigned long long>(seed), o.name.c_str(), seg.found, iou, seg.area,
                  cv::countNonZero(truth), seg.fraction_off_plane, seg.reason.c_str());
      ++scored;
      ious.push_back(iou);
      worst[o.name] = worst.count(o.name) ? std::min(worst[o.name], iou) : iou;
    }
  }
  // Measured: 17 framed; IoU 0.63-0.90 but for one sponge (0.17: a strip of table that the wood
  // block beside it hides from the right camera joins it to the plain wall behind).
  EXPECT_GE(scored, 16);
  std::sort(ious.begin(), ious.end());
  EXPECT_GE(ious[ious.size() / 2], 0.8) << "median intersection over union";
  EXPECT_GE(std::count_if(ious.begin(), ious.end(), [](double x) { return x >= 0.6; }), scored - 1);
  for (const char* plain : {"011_banana", "016_pear", "036_wood_block"}) {
    ASSERT_TRUE(worst.count(plain)) << plain << " never framed";
    EXPECT_GE(worst[plain], 0.6) << plain;
  }
}

// A fixation beside a plain object (a change placed a few centimetres off it): the segment nearest
// the fixation, looked for within the corrective saccade's radius (160 px), gives the point
// (SegmentCentre) that the corrective saccade looks at, and the object is then near the foveal
// centre. (8 cm off, the default 80 px finds these segments too; the count is printed.)
TEST(ParallaxOnSimulatedYcbScenes, TheCentreOfASegmentBesideTheFixationBringsTheObjectToTheFovealCentre) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  test::YcbScenes setup(ycb);
  const std::vector<std::string> names = {"011_banana", "016_pear", "026_sponge", "036_wood_block"};
  const std::vector<std::string> refs = test::YcbReferences(names);
  const MeshLibrary library(refs);
  RandomSceneOptions placement;
  placement.objects = static_cast<int>(refs.size());
  const PlaneModel table;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  ParallaxOptions wide;
  wide.search_radius = 160;
  int trials = 0, found_default = 0, found_wide = 0, centred = 0;
  std::vector<double> before_px, after_px;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const LoadedScene scene = RandomScene(setup.base, library, seed, placement);
    SceneRenderer renderer(scene, setup.head);
    for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
      const SceneObject& o = scene.scene.objects[i];
      const auto id = static_cast<uint16_t>(i + 2);
      // The head looks 8 cm beside the object's foot, across its line of sight (sides alternate).
      const Eigen::Vector3d foot(o.x, o.y, 0.02);
      const Eigen::Vector3d sight =
          foot - setup.head.WorldFromCamera(CameraId::kFovealLeft, setup.base.joints).translation();
      const Eigen::Vector3d across = up.cross(sight).normalized() * ((i + seed) % 2 ? 0.08 : -0.08);
      const Eigen::Vector3d beside = foot + across;
      // The head aimed at `at` (its posture to `aimed` when given): the object's distance from the
      // foveal centre (-1: hidden or out of view).
      const auto centre_offset = [&](const Eigen::Vector3d& at, JointState* aimed, RenderedFrames* out) {
        const JointState q = test::AimFovealAt(setup.head, setup.base.joints, at);
        if (aimed) *aimed = q;
        *out = renderer.Render(q, true);
        const auto& fl = out->cameras[Index(CameraId::kFovealLeft)];
        const cv::Moments m = cv::moments(fl.ids == id, true);
        if (m.m00 < 500) return -1.0;  // hidden or out of view
        const Eigen::Vector2d pp = *HeadStereo(setup.head, q, true).left.Project(Eigen::Vector3d(0, 0, 1));
        return std::hypot(m.m10 / m.m00 - pp.x(), m.m01 / m.m00 - pp.y());
      };
      JointState q;
      RenderedFrames frames;
      const double before = centre_offset(beside, &q, &frames);
      if (before < 0) continue;
      const StereoGeometry g = HeadStereo(setup.head, q, true);
      const auto& fl = frames.cameras[Index(CameraId::kFovealLeft)];
      const auto& fr = frames.cameras[Index(CameraId::kFovealRight)];
      const Eigen::Vector2d fix = *g.left.Project(g.world_from_left.inverse() * beside);
      const uint16_t at_fixation = fl.ids.at<uint16_t>(cv::Point(static_cast<int>(fix.x()), static_cast<int>(fix.y())));
      if (at_fixation >= 2) continue;  // the head looks at another object: that one is where it looks
      ++trials;
      found_default += SegmentAbovePlane(fl.color, fr.color, g, table, beside, {}).found;
      const ParallaxSegment seg = SegmentAbovePlane(fl.color, fr.color, g, table, beside, wide);
      const std::optional<Eigen::Vector3d> corrected = SegmentCentre(seg, g, up, beside);
      double after = -1;
      if (corrected) {
        ++found_wide;
        RenderedFrames again;
        after = centre_offset(*corrected, nullptr, &again);
        centred += after >= 0 && after < 0.5 * before;
      }
      before_px.push_back(before);
      // No correction, or the object out of view after it: no better than before, for the median.
      after_px.push_back(after >= 0 ? after : 1e9);
      std::printf("seed %llu %-16s object %.0f px from the foveal centre; corrected: %s, then %.0f px\n",
                  static_cast<unsigned long long>(seed), o.name.c_str(), before, corrected ? "yes" : "no", after);
    }
  }
  std::sort(before_px.begin(), before_px.end());
  std::sort(after_px.begin(), after_px.end());
  const auto median = [](const std::vector<double>& v) { return v.empty() ? -1.0 : v[v.size() / 2]; };
  std::printf(
      "[ measured ] %d fixations 8 cm beside a plain object: a segment within the default radius %d, within 160 px "
      "%d; the object's centre at under half its distance from the foveal centre after the correction: %d; median "
      "%.0f px before, %.0f px after\n",
      trials, found_default, found_wide, centred, median(before_px), median(after_px));
  EXPECT_GE(trials, 8);
  EXPECT_GE(centred, 0.8 * trials);
  EXPECT_LT(median(after_px), 0.3 * median(before_px));
}

}  // namespace
}  // namespace saccade::sim
