#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "engine/features/stereo_matcher.h"
#include "tests/support/synthetic_stereo.h"

namespace saccade {
namespace {
using test::Intrinsics;
using test::RightView;
using test::Texture;
using test::VergingPair;

TEST(InterestPoints, HarrisFindsCheckerboardCornersAtSubPixelPositions) {
  cv::Mat img(240, 320, CV_8U, cv::Scalar(255));
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x)
      if ((x + y) % 2) cv::rectangle(img, cv::Rect(40 + 40 * x, 40 + 40 * y, 40, 40), cv::Scalar(0), cv::FILLED);
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.0);
  InterestPointOptions options;
  options.use_mser = false;
  const auto points = DetectInterestPoints(img, options);
  int inner = 0;
  for (int y = 1; y < 4; ++y) {
    for (int x = 1; x < 6; ++x) {
      const cv::Point2f corner(40.f + 40 * x - 0.5f, 40.f + 40 * y - 0.5f);  // between pixels
      double best = 1e9;
      for (const auto& k : points) best = std::min(best, cv::norm(k.pt - corner));
      EXPECT_LT(best, 0.3) << "corner " << x << "," << y;
      inner += best < 0.3;
    }
  }
  EXPECT_EQ(inner, 15);
  for (const auto& k : points) EXPECT_EQ(k.class_id, static_cast<int>(PointSource::kHarris));
}

TEST(InterestPoints, MserFindsBlobCentres) {
  cv::Mat img(240, 320, CV_8U, cv::Scalar(200));
  const std::vector<cv::Point2f> centres = {{60.f, 60.f}, {160.f, 120.f}, {250.f, 180.f}};
  for (const auto& c : centres)
    cv::circle(img, cv::Point(static_cast<int>(c.x), static_cast<int>(c.y)), 12, cv::Scalar(40), cv::FILLED);
  InterestPointOptions options;
  options.harris_max_corners = 0;
  const auto points = DetectInterestPoints(img, options);
  for (const auto& c : centres) {
    double best = 1e9;
    float size = 0;
    for (const auto& k : points) {
      if (cv::norm(k.pt - c) < best) {
        best = cv::norm(k.pt - c);
        size = k.size;
      }
    }
    EXPECT_LT(best, 0.6);
    EXPECT_NEAR(size, 24.f, 3.f);  // the circle's diameter
  }
}

TEST(SiftOctaves, LargerPointsAreDescribedOnCoarserOctaves) {
  std::vector<cv::KeyPoint> k = {cv::KeyPoint({10, 10}, 4), cv::KeyPoint({10, 10}, 8), cv::KeyPoint({10, 10}, 16),
                                 cv::KeyPoint({10, 10}, 48)};
  AssignSiftOctaves(k);
  int previous = -1;
  for (const auto& p : k) {
    const int octave = p.octave & 255;
    EXPECT_GE(octave, previous);
    previous = octave;
  }
  EXPECT_EQ(k.front().octave & 255, 0);
  EXPECT_GE(k.back().octave & 255, 3);
}

TEST(Triangulation, MidpointRecoversPointsAndRefusesParallelRays) {
  const Isometry3d right_from_left = MakeIsometry({-0.093, 0.001, 0.0}, 0.0, -0.05, 0.01);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.3, 0.3), z(0.4, 2.0);
  for (int i = 0; i < 100; ++i) {
    const double pz = z(rng), py = u(rng), px = u(rng);  // in turn (the order of arguments is unspecified)
    const Eigen::Vector3d p(px, py, pz);
    const Eigen::Vector3d q = right_from_left * p;
    const auto t = TriangulateMidpoint(p.head<2>() / p.z(), q.head<2>() / q.z(), right_from_left);
    ASSERT_TRUE(t.has_value());
    EXPECT_LT((*t - p).norm(), 1e-9);
  }
  EXPECT_FALSE(TriangulateMidpoint({0.1, 0.0}, {0.1, 0.0}, Isometry3d::Identity()).has_value());
}

TEST(StereoMatcher, MatchesAVergingPairAndTriangulatesTheTrueDepth) {
  StereoGeometry g;
  g.left = PinholeCamera(Intrinsics(533));
  g.right = PinholeCamera(Intrinsics(533));
  // Eyes 93 mm apart, each turned 2.7 degrees inwards: unrectified.
  g.right_from_left = MakeIsometry({0, 0, 0}, 0, 0, 0);
  const double verge = 0.047;
  const Eigen::Matrix3d r_right = Eigen::AngleAxisd(-verge, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d r_left = Eigen::AngleAxisd(verge, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Isometry3d world_from_left = Isometry3d::Identity(), world_from_right = Isometry3d::Identity();
  world_from_left.linear() = r_left;
  world_from_left.translation() = Eigen::Vector3d(-0.0465, 0, 0);
  world_from_right.linear() = r_right;
  world_from_right.translation() = Eigen::Vector3d(0.0465, 0, 0);
  g.right_from_left = world_from_right.inverse() * world_from_left;
  const double depth = 1.0;
  const cv::Mat left = Texture({640, 480}, 3);
  const cv::Mat right = RightView(left, g, depth);
  const FeatureSet fl = ExtractFeatures(left, {}), fr = ExtractFeatures(right, {});
  StereoMatchOptions options;
  const StereoMatchReport report = MatchStereo(fl, fr, g, options);
  ASSERT_GT(report.matches.size(), 150u);
  int correct = 0;
  for (const auto& m : report.matches) {
    // The left ray meets the plane z = depth (left frame) where the truth lies.
    const Eigen::Vector2d n = g.left.PixelToNormalized({m.left_px.x, m.left_px.y});
    const Eigen::Vector3d truth(n.x() * depth, n.y() * depth, depth);
    correct += (m.point_in_left - truth).norm() < 0.01 * depth;
  }
  EXPECT_GE(correct, 0.98 * report.matches.size()) << correct << " of " << report.matches.size();
  EXPECT_LE(report.after_mutual, report.after_ratio);
  EXPECT_LE(report.triangulated, report.after_zncc);
}

TEST(StereoMatcher, RightPointsLieOnTheEpipolarLinesOfTheirLeftPoints) {
  // The detected right corner may lie up to the epipolar band off the line; the matcher moves it
  // onto the line before refining, so that both ends are images of one ray.
  const StereoGeometry g = VergingPair();
  const cv::Mat left = Texture({640, 480}, 5);
  const cv::Mat right = RightView(left, g, 0.9);
  const StereoMatchReport report = MatchStereo(ExtractFeatures(left, {}), ExtractFeatures(right, {}), g, {});
  ASSERT_GT(report.matches.size(), 150u);
  const Eigen::Vector3d t = g.right_from_left.translation();
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Matrix3d essential = tx * g.right_from_left.linear();
  double worst = 0;
  for (const auto& m : report.matches) {
    const Eigen::Vector2d nl = g.left.PixelToNormalized({m.left_px.x, m.left_px.y});
    const Eigen::Vector2d nr = g.right.PixelToNormalized({m.right_px.x, m.right_px.y});
    const Eigen::Vector3d line = essential * Eigen::Vector3d(nl.x(), nl.y(), 1);  // in the right image
    const double pixels = 533 * std::abs(line.dot(Eigen::Vector3d(nr.x(), nr.y(), 1))) / line.head<2>().norm();
    worst = std::max(worst, pixels);
  }
  EXPECT_LT(worst, 0.02) << "pixels off the epipolar line";
}

/// The features of `all` at every other keypoint: the points a detector found in one image only.
FeatureSet EveryOtherPoint(const FeatureSet& all) {
  FeatureSet out = all;
  out.keypoints.clear();
  out.descriptors = cv::Mat();
  for (size_t k = 0; k < all.keypoints.size(); k += 2) {
    out.keypoints.push_back(all.keypoints[k]);
    out.descriptors.push_back(all.descriptors.row(static_cast<int>(k)));
  }
  return out;
}

TEST(StereoMatcher, FindsAlongTheEpipolarLineTheLeftPointsThatNoRightInterestPointMatches) {
  const StereoGeometry g = VergingPair();
  const double depth = 1.1;
  const cv::Mat left = Texture({640, 480}, 7);
  const FeatureSet fl = ExtractFeatures(left, {});
  const FeatureSet fr = EveryOtherPoint(ExtractFeatures(RightView(left, g, depth), {}));
  StereoMatchOptions without;
  without.line_search = false;
  const StereoMatchReport points_only = MatchStereo(fl, fr, g, without);
  StereoMatchOptions with = without;
  with.line_search = true;
  const StereoMatchReport report = MatchStereo(fl, fr, g, with);
  ASSERT_GT(points_only.matches.size(), 100u);
  EXPECT_EQ(points_only.along_line, 0);
  // Half the right points are gone: the line search finds most of their left points again.
  EXPECT_GE(report.along_line, 0.5 * static_cast<double>(points_only.matches.size())) << report.along_line;
  EXPECT_EQ(report.matches.size(), static_cast<size_t>(report.supported));
  int along_line = 0, correct = 0;
  for (const auto& m : report.matches) {
    if (m.right >= 0) continue;
    ++along_line;
    const Eigen::Vector2d n = g.left.PixelToNormalized({m.left_px.x, m.left_px.y});
    correct += (m.point_in_left - Eigen::Vector3d(n.x() * depth, n.y() * depth, depth)).norm() < 0.01 * depth;
  }
  EXPECT_EQ(along_line, report.along_line);
  EXPECT_GE(correct, 0.98 * along_line) << correct << " of " << along_line;
}

TEST(StereoMatcher, TheLineSearchAddsNoSecondMatchAtAnImagePointAlreadyMatched) {
  // Every left point twice, 1 pixel apart (a Harris corner at an MSER centre): the mutual check
  // keeps one of each pair, and the line search must not add the other.
  const StereoGeometry g = VergingPair();
  const cv::Mat left = Texture({640, 480}, 9);
  const FeatureSet single = ExtractFeatures(left, {});
  FeatureSet doubled = single;
  for (size_t k = 0; k < single.keypoints.size(); ++k) {
    cv::KeyPoint twin = single.keypoints[k];
    twin.pt.x += 1.0f;
    doubled.keypoints.push_back(twin);
    doubled.descriptors.push_back(single.descriptors.row(static_cast<int>(k)));
  }
  const FeatureSet fr = ExtractFeatures(RightView(left, g, 1.0), {});
  StereoMatchOptions options;
  options.line_search = true;
  const StereoMatchReport once = MatchStereo(single, fr, g, options);
  const StereoMatchReport report = MatchStereo(doubled, fr, g, options);
  ASSERT_GT(once.matches.size(), 100u);
  // Pairs of matches at one image point of which the line search found one (detectors' own
  // neighbours, a Harris corner beside an MSER centre, may both match their right points).
  auto pairs_along_line = [](const StereoMatchReport& r, double pixels) {
    int n = 0;
    for (size_t a = 0; a < r.matches.size(); ++a)
      for (size_t b = a + 1; b < r.matches.size(); ++b)
        n += (r.matches[a].right < 0 || r.matches[b].right < 0) &&
             cv::norm(r.matches[a].left_px - r.matches[b].left_px) < pixels;
    return n;
  };
  const int pairs = pairs_along_line(report, options.line_search_min_separation);
  EXPECT_EQ(pairs, 0);
  EXPECT_GE(report.matches.size(), 0.9 * static_cast<double>(once.matches.size()));
  const double separation = options.line_search_min_separation;
  options.line_search_min_separation = 0;
  EXPECT_GT(pairs_along_line(MatchStereo(doubled, fr, g, options), separation), 10)
      << "the test's twins are not matched twice without the check";
}

TEST(StereoMatcher, DropsJunctionsOfAnOutlineWithABackgroundEdgeAlongTheEpipolarLine) {
  // A textured board at 0.8 m in front of a backdrop of horizontal stripes at 1.6 m, rectified.
  // Where the board's vertical sides cross a stripe edge, Harris finds T-junctions: the board
  // half of their patch pins the board's disparity, the stripe half fits any shift along the line
  // and so cannot confirm it. Such a "corner" is a point of neither surface, and it slides along
  // the outline when the board moves: the matcher must drop it.
  StereoGeometry g;
  g.left = PinholeCamera(Intrinsics(533));
  g.right = PinholeCamera(Intrinsics(533));
  g.right_from_left.translation() = Eigen::Vector3d(-0.093, 0, 0);
  const cv::Size size(640, 480);
  cv::Mat backdrop(size, CV_8UC3);
  std::vector<int> stripe_edges;
  cv::RNG rng(7);
  for (int y = 0, k = 0; y < size.height; ++k) {
    const int h = rng.uniform(14, 30);
    backdrop.rowRange(y, std::min(y + h, size.height))
        .setTo(cv::Scalar::all(k % 2 ? 60 + rng.uniform(0, 40) : 170 + rng.uniform(0, 50)));
    y += h;
    stripe_edges.push_back(y);
  }
  const cv::Mat board = Texture({240, 300}, 11);
  const int x0 = 200, y0 = 90;
  const double disparity = 533 * 0.093 / 0.8;  // 62 px; the stripes look the same at any disparity
  auto view = [&](double shift) {
    cv::Mat img = backdrop.clone();
    cv::Mat moved;
    const cv::Mat a = (cv::Mat_<double>(2, 3) << 1, 0, x0 - shift, 0, 1, y0);
    cv::warpAffine(board, img, a, size, cv::INTER_CUBIC, cv::BORDER_TRANSPARENT);
    return img;
  };
  const cv::Mat left = view(0), right = view(disparity);
  const FeatureSet fl = ExtractFeatures(left, {}), fr = ExtractFeatures(right, {});
  auto junctions = [&](const StereoMatchOptions& options, int* board_matches) {
    int n = 0;
    *board_matches = 0;
    for (const auto& m : MatchStereo(fl, fr, g, options).matches) {
      const bool on_side = std::abs(m.left_px.x - (x0 - 0.5f)) < 1.5f || std::abs(m.left_px.x - (x0 + 239.5f)) < 1.5f;
      bool at_edge = false;
      for (int e : stripe_edges) at_edge = at_edge || std::abs(m.left_px.y - (e - 0.5f)) < 2.5f;
      n += on_side && at_edge && m.left_px.y > y0 && m.left_px.y < y0 + 300;
      *board_matches +=
          m.left_px.x > x0 + 3 && m.left_px.x < x0 + 237 && std::abs((m.left_px.x - m.right_px.x) - disparity) < 1.0;
    }
    return n;
  };
  StereoMatchOptions without;
  without.min_half_peak_margin = 0;
  int board_without = 0, board_with = 0;
  const int kept_without = junctions(without, &board_without);
  const int kept_with = junctions({}, &board_with);
  EXPECT_GE(kept_without, 4) << "the scene must produce junction matches for this test to mean anything";
  EXPECT_LE(kept_with, kept_without / 10) << kept_without << " without the check";
  // The board's own texture is still matched. The check has a price: points of this smooth,
  // blurred texture with a half whose correlation is nearly flat over +-3 px are refused too
  // (about a quarter of them here).
  EXPECT_GE(board_with, 0.7 * board_without);
  EXPECT_GT(board_with, 100);
}

TEST(StereoMatcher, RefusesImagesThatDoNotFitTheCalibration) {
  StereoGeometry g;
  g.left = PinholeCamera(Intrinsics(533));
  g.right = PinholeCamera(Intrinsics(533));
  g.right_from_left.translation() = Eigen::Vector3d(-0.093, 0, 0);
  const cv::Mat small = Texture({320, 240}, 1);
  const FeatureSet f = ExtractFeatures(small, {});
  EXPECT_THROW(MatchStereo(f, f, g, {}), std::invalid_argument);
  EXPECT_THROW(ExtractFeatures(cv::Mat(), {}), std::invalid_argument);
}

}  // namespace
}  // namespace saccade
