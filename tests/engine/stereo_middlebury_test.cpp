// Real data: stereo matches on the Middlebury 2014 training scenes (quarter resolution) against
// their ground-truth disparities, on non-occluded pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "engine/features/stereo_matcher.h"
#include "engine/util/pfm.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {
namespace fs = std::filesystem;

struct SceneScore {
  std::string name;
  int scored = 0, correct = 0;
};

SceneScore ScoreScene(const fs::path& dir) {
  const MiddleburyCalibration calib = ReadMiddleburyCalibration((dir / "calib.txt").string());
  const StereoGeometry geometry = StereoGeometry::FromCalibration(calib.stereo);
  const cv::Mat left = cv::imread((dir / "im0.png").string()), right = cv::imread((dir / "im1.png").string());
  const cv::Mat gt = ReadPfm((dir / "disp0GT.pfm").string());
  const cv::Mat mask = cv::imread((dir / "mask0nocc.png").string(), cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(gt.size(), left.size()) << dir;
  StereoMatchOptions options;
  options.min_depth = 0.95 * calib.Depth(calib.ndisp);
  options.max_depth = 1.05 * calib.Depth(0);
  const FeatureSet fl = ExtractFeatures(left, {}), fr = ExtractFeatures(right, {});
  const StereoMatchReport report = MatchStereo(fl, fr, geometry, options);
  SceneScore score{dir.filename().string()};
  for (const StereoMatch& m : report.matches) {
    const int x = static_cast<int>(std::lround(m.left_px.x)), y = static_cast<int>(std::lround(m.left_px.y));
    const float truth = gt.at<float>(y, x);
    if (mask.at<uchar>(y, x) != 255 || !std::isfinite(truth)) continue;
    ++score.scored;
    score.correct += std::abs((m.left_px.x - m.right_px.x) - truth) <= 1.0;
    // The triangulated depth is the one the disparity implies (to the 0.4 px vertical
    // disparity these pairs keep, which the midpoint absorbs).
    EXPECT_NEAR(m.point_in_left.z(), calib.Depth(m.left_px.x - m.right_px.x), 5e-3 * m.point_in_left.z());
  }
  return score;
}

TEST(StereoMatcherMiddlebury, NinetyFourPercentOfMatchesWithinOnePixelOfGroundTruth) {
  SACCADE_REQUIRE_DATA(root, "middlebury");
  std::vector<fs::path> scenes;
  for (const auto& e : fs::directory_iterator(root)) {
    if (fs::exists(e.path() / "calib.txt")) scenes.push_back(e.path());
  }
  std::sort(scenes.begin(), scenes.end());
  ASSERT_EQ(scenes.size(), 15u);
  int scored = 0, correct = 0;
  for (const auto& dir : scenes) {
    const SceneScore s = ScoreScene(dir);
    std::printf("[ measured ] %-12s %4d matches on non-occluded pixels, %5.1f %% within 1 px\n", s.name.c_str(),
                s.scored, 100.0 * s.correct / std::max(1, s.scored));
    scored += s.scored;
    correct += s.correct;
  }
  const double rate = static_cast<double>(correct) / scored;
  std::printf("[ measured ] pooled: %d of %d = %.2f %%, %.0f matches per scene\n", correct, scored, 100 * rate,
              scored / 15.0);
  EXPECT_GE(rate, 0.94);
  EXPECT_GE(scored / 15.0, 300.0);
}

TEST(MiddleburyCalibration, ReadsCalibTxtAndRefusesBrokenOnes) {
  SACCADE_REQUIRE_DATA(calib_path, "middlebury/Adirondack/calib.txt");
  const MiddleburyCalibration c = ReadMiddleburyCalibration(calib_path);
  EXPECT_NEAR(c.stereo.left.fx, 1038.018, 1e-9);
  EXPECT_NEAR(c.stereo.right.cx - c.stereo.left.cx, c.doffs, 1e-9);
  EXPECT_NEAR(c.baseline_m, 0.176252, 1e-9);
  EXPECT_EQ(c.stereo.left.width, 718);
  EXPECT_EQ(c.ndisp, 73);
  EXPECT_NEAR(ReadAnyStereoCalibration(calib_path).right_from_left.translation().x(), -0.176252, 1e-9);
  const fs::path broken = fs::temp_directory_path() / "saccade_broken_calib.txt";
  std::ofstream(broken) << "cam0=[1000 0 300; 0 1000 200; 0 0 1]\ncam1=[1000 0 310; 0 1000 "
                           "200]\nbaseline=100\nwidth=640\nheight=480\nndisp=64\ndoffs=10\n";
  try {
    ReadMiddleburyCalibration(broken.string());
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("cam1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace saccade
