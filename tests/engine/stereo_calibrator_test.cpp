// Real data: OpenCV's own chessboard stereo pairs (9x6 inner corners, unit squares).
#include "engine/geometry/stereo_calibrator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "engine/geometry/stereo.h"
#include "tests/support/test_data.h"

namespace saccade {
namespace {
namespace fs = std::filesystem;

TEST(StereoCalibrator, OpenCvChessboardPairsCalibrateBelowSixTenthsOfAPixel) {
  SACCADE_REQUIRE_DATA(list, "opencv-stereo-calib/stereo_calib.xml");
  const auto pairs = ReadStereoImageList(list);
  ASSERT_EQ(pairs.size(), 13u);
  const StereoCalibrationResult r = CalibrateStereo(pairs, {});
  std::printf("[ measured ] %d pairs used, %zu skipped, RMS %.3f px (left %.3f, right %.3f), baseline %.3f squares\n",
              r.pairs_used, r.skipped.size(), r.rms, r.left_rms, r.right_rms,
              r.calibration.right_from_left.translation().norm());
  EXPECT_LE(r.rms, 0.6);
  EXPECT_GE(r.pairs_used, 10);
  // Relative geometry: triangulated neighbouring corners are one square apart.
  const StereoGeometry g = StereoGeometry::FromCalibration(r.calibration);
  std::vector<double> deviation;
  for (size_t p = 0; p < r.left_corners.size(); ++p) {
    std::vector<Eigen::Vector3d> points;
    for (size_t i = 0; i < r.left_corners[p].size(); ++i) {
      const auto& l = r.left_corners[p][i];
      const auto& rr = r.right_corners[p][i];
      const auto x = TriangulateMidpoint(g.left.PixelToNormalized({l.x, l.y}), g.right.PixelToNormalized({rr.x, rr.y}),
                                         g.right_from_left);
      ASSERT_TRUE(x.has_value());
      points.push_back(*x);
    }
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x + 1 < 9; ++x)
        deviation.push_back(std::abs((points[y * 9 + x + 1] - points[y * 9 + x]).norm() - 1.0));
  }
  std::sort(deviation.begin(), deviation.end());
  const double median = deviation[deviation.size() / 2], p95 = deviation[deviation.size() * 95 / 100];
  std::printf(
      "[ measured ] triangulated square edges: median deviation %.4f, 95th percentile %.4f, worst %.4f squares\n",
      median, p95, deviation.back());
  EXPECT_LT(median, 0.01);
  EXPECT_LT(p95, 0.03);
}

TEST(StereoCalibrator, BadListsAndImagesAreRefusedWithTheFile) {
  const fs::path dir = fs::temp_directory_path() / "saccade_calib_list";
  fs::create_directories(dir);
  std::ofstream(dir / "odd.xml") << "<?xml "
                                    "version=\"1.0\"?>\n<opencv_storage>\n<imagelist>\n\"a.jpg\"\n\"b.jpg\"\n\"c."
                                    "jpg\"\n</imagelist>\n</opencv_storage>\n";
  try {
    ReadStereoImageList((dir / "odd.xml").string());
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("pairs"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "empty.jpg") << "";
  try {
    CalibrateStereo({{(dir / "empty.jpg").string(), (dir / "empty.jpg").string()}}, {});
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("empty.jpg"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadStereoImageList((dir / "missing.xml").string()), CalibrationError);
}

}  // namespace
}  // namespace saccade
