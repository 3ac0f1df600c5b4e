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
  std::vector<std::string> refs;
  for (const auto& n : names) refs.push_back("data:ycb/" + n);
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

}  // namespace
}  // namespace saccade::sim
