// The search for features in the images where the object's motion puts them, on a textured plane
// seen by a verging pair and moved rigidly: ground truth from the plane.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "engine/features/stereo_matcher.h"
#include "engine/hypotheses/perception.h"
#include "engine/validation/image_tracking.h"
#include "engine/validation/validation.h"
#include "tests/support/synthetic_stereo.h"

namespace saccade {
namespace {

constexpr double kDepth = 0.6;  // the plane z = kDepth of the left camera (= world) before the move

/// The plane's move: turned by 8 degrees about the camera's axis through its centre, then shifted.
Isometry3d PlaneMotion() {
  const Eigen::Vector3d centre(0, 0, kDepth), shift(0.02, 0.01, 0);
  Isometry3d m = Isometry3d::Identity();
  m.linear() = Eigen::AngleAxisd(8 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.translation() = centre - m.linear() * centre + shift;
  return m;
}

/// The map of the plane's points into a camera's frame after the move: X -> camera_from_left * motion * X,
/// linear on the plane z = kDepth (n = (0, 0, 1), X = X n^T X / kDepth).
Eigen::Matrix3d OnPlane(const Isometry3d& camera_from_left, const Isometry3d& motion) {
  const Isometry3d t = camera_from_left * motion;
  return t.linear() + t.translation() * Eigen::RowVector3d(0, 0, 1.0 / kDepth);
}

cv::Mat Grey(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

/// The stereo cloud the interest points of a pair give.
FeatureCloud Detected(const cv::Mat& left, const cv::Mat& right, const StereoGeometry& g) {
  StereoCloud cloud;
  cloud.left = ExtractFeatures(left, {});
  cloud.right = ExtractFeatures(right, {});
  cloud.stereo = MatchStereo(cloud.left, cloud.right, g, {});
  return FeatureCloud::FromStereo(cloud);
}

struct Move {
  StereoGeometry g = test::VergingPair();
  FeatureCloud before, after;  // after: its images only, as though the detector found nothing again
  std::vector<int> all;
  Move() {
    const cv::Mat left = test::Texture({640, 480}, 11);
    before = Detected(left, test::RightView(left, g, kDepth), g);
    const Isometry3d motion = PlaneMotion();
    const CameraIntrinsics& k = g.left.intrinsics();
    after.left_gray = Grey(test::PlaneView(left, k, k, OnPlane(Isometry3d::Identity(), motion)));
    after.right_gray = Grey(test::PlaneView(left, k, g.right.intrinsics(), OnPlane(g.right_from_left, motion)));
    all.resize(before.size());
    std::iota(all.begin(), all.end(), 0);
  }
  /// Every feature before the move looked for after it under `motion`.
  ImageTrackingReport Search(const Isometry3d& motion, const std::vector<bool>* unmatched = nullptr) {
    return FindAgainInImages({&before, g}, all, g, after, motion, StereoMatchOptions{}, ImageTrackingOptions{},
                             unmatched);
  }
};

TEST(FindAgainInImages, FindsTheFeaturesWhereTheMotionPutsThemInBothImages) {
  Move move;
  ASSERT_GT(move.before.size(), 150u);
  const Isometry3d motion = PlaneMotion();
  const ImageTrackingReport r = move.Search(motion);
  EXPECT_GE(r.looked_for, 0.8 * static_cast<double>(move.before.size()));
  EXPECT_GE(r.found, 0.7 * r.looked_for) << r.found << " of " << r.looked_for;
  ASSERT_EQ(move.after.size(), static_cast<size_t>(r.found));
  // Each point found lies on the moved plane where its left ray meets it, and carries the
  // descriptor it had before the move.
  const Eigen::Vector3d normal = motion.linear() * Eigen::Vector3d::UnitZ();
  const double offset = normal.dot(motion * Eigen::Vector3d(0, 0, kDepth));
  int precise = 0;
  for (const FeatureMatch& m : r.matches) {
    const Eigen::Vector3d& p = move.after.world[static_cast<size_t>(m.after)];
    const cv::Point2f px = move.after.image[static_cast<size_t>(m.after)];
    const Eigen::Vector3d ray = move.g.left.PixelToRay({px.x, px.y});
    const Eigen::Vector3d truth = ray * (offset / normal.dot(ray));
    precise += (p - truth).norm() < 0.002;
    EXPECT_EQ(cv::norm(move.after.descriptors.row(m.after), move.before.descriptors.row(m.before)), 0.0);
  }
  EXPECT_GE(precise, 0.95 * r.found) << precise << " of " << r.found << " within 2 mm of the plane";
}

TEST(FindAgainInImages, FindsNothingWhereAWrongMotionPutsTheFeatures) {
  Move move;
  // 1.5 cm beside the true motion: 13 pixels at 0.6 m, beyond the search around each prediction.
  const Isometry3d wrong = Eigen::Translation3d(0.015, 0, 0) * PlaneMotion();
  const ImageTrackingReport r = move.Search(wrong);
  EXPECT_GE(r.looked_for, 100);
  EXPECT_LE(r.found, 0.02 * r.looked_for) << r.found << " of " << r.looked_for;
}

TEST(FindAgainInImages, AtThePointsTheCloudHasAddsNothingAndMatchesThoseNoMatchHolds) {
  Move move;
  const Isometry3d motion = PlaneMotion();
  const ImageTrackingReport first = move.Search(motion);
  ASSERT_GT(first.found, 50);
  // Searched again, every feature finds a point of the cloud where it is: nothing is added.
  const size_t size = move.after.size();
  EXPECT_EQ(move.Search(motion).found, 0);
  EXPECT_EQ(move.after.size(), size);
  // Those points stand for points the detector found whose descriptors no match took: the search
  // matches each feature to the point where it is, adding none.
  const std::vector<bool> unmatched(size, true);
  const ImageTrackingReport again = move.Search(motion, &unmatched);
  EXPECT_EQ(move.after.size(), size);
  EXPECT_EQ(again.at_existing_points, again.found);
  EXPECT_GE(again.found, 0.9 * first.found) << again.found << " of " << first.found;
  std::map<int, int> first_point;
  for (const FeatureMatch& m : first.matches) first_point[m.before] = m.after;
  int same = 0;
  for (const FeatureMatch& m : again.matches) same += first_point.count(m.before) && first_point[m.before] == m.after;
  EXPECT_GE(same, 0.98 * again.found) << same << " of " << again.found << " matched to the point found for them";
  // Points a match holds already are not matched again.
  const std::vector<bool> held(size, false);
  EXPECT_EQ(move.Search(motion, &held).found, 0);
}

/// Both sides of the move detected, the detector having found before it only every third point
/// it finds after it; the RBMF of the whole view before validated on what the two share.
struct DetectedBothWays {
  StereoGeometry g = test::VergingPair();
  FeatureCloud before, after;
  ValidationReport report;
  DetectedBothWays() {
    const cv::Mat left = test::Texture({640, 480}, 11);
    const Isometry3d motion = PlaneMotion();
    const CameraIntrinsics& k = g.left.intrinsics();
    before = Detected(left, test::RightView(left, g, kDepth), g);
    after = Detected(test::PlaneView(left, k, k, OnPlane(Isometry3d::Identity(), motion)),
                     test::PlaneView(left, k, g.right.intrinsics(), OnPlane(g.right_from_left, motion)), g);
    before = EveryThird(before);
    std::vector<int> all(before.size());
    std::iota(all.begin(), all.end(), 0);
    report = ValidateHypothesis(before, all, after, ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), {});
  }
  static FeatureCloud EveryThird(const FeatureCloud& c) {
    FeatureCloud out;
    out.left_gray = c.left_gray;
    out.right_gray = c.right_gray;
    for (size_t i = 0; i < c.size(); i += 3) {
      out.world.push_back(c.world[i]);
      out.in_camera.push_back(c.in_camera[i]);
      out.image.push_back(c.image[i]);
      out.descriptors.push_back(c.descriptors.row(static_cast<int>(i)));
    }
    return out;
  }
};

TEST(ConfirmFoundBefore, FindsInTheImagesBeforeTheMoveThePointsTheDetectorFoundOnlyAfterIt) {
  DetectedBothWays move;
  ASSERT_TRUE(move.report.validated) << move.report.reason;
  const size_t before_size = move.before.size(), confirmed = move.report.confirmed.size();
  ASSERT_GT(move.after.size(), 2 * confirmed) << "most points after the move have no point before it";
  const ImageTrackingReport r = ConfirmFoundBefore({&move.after, move.g}, move.g, move.before, StereoMatchOptions{},
                                                   ImageTrackingOptions{}, move.report);
  // Of the points after the move that nothing confirmed, most are found before it.
  const double unconfirmed = static_cast<double>(move.after.size() - confirmed);
  EXPECT_GE(r.found, 0.5 * unconfirmed) << r.found << " of " << unconfirmed;
  ASSERT_EQ(move.before.size(), before_size + static_cast<size_t>(r.found - r.at_existing_points));
  ASSERT_EQ(move.report.confirmed.size(), confirmed + static_cast<size_t>(r.found));
  // Each found point is a confirmed match to a point after the move that was not confirmed, from
  // a point before it that no match held (the detector found it, its descriptor was refused) or
  // one added there, with the descriptor of its point after the move. It lies on the plane before
  // the move (z = kDepth) where its left ray meets it, and where the true motion's inverse puts
  // its point after the move.
  std::vector<bool> after_confirmed(move.after.size(), false), before_confirmed(before_size, false);
  for (size_t k = 0; k < confirmed; ++k) {
    after_confirmed[static_cast<size_t>(move.report.confirmed[k].after)] = true;
    before_confirmed[static_cast<size_t>(move.report.confirmed[k].before)] = true;
  }
  const Isometry3d back = PlaneMotion().inverse();
  int precise = 0, at_existing = 0;
  for (size_t k = confirmed; k < move.report.confirmed.size(); ++k) {
    const FeatureMatch& m = move.report.confirmed[k];
    EXPECT_FALSE(after_confirmed[static_cast<size_t>(m.after)]);
    if (m.before < static_cast<int>(before_size)) {
      ++at_existing;
      EXPECT_FALSE(before_confirmed[static_cast<size_t>(m.before)]);
    } else {
      EXPECT_EQ(cv::norm(move.before.descriptors.row(m.before), move.after.descriptors.row(m.after)), 0.0);
    }
    const Eigen::Vector3d& p = move.before.world[static_cast<size_t>(m.before)];
    const cv::Point2f px = move.before.image[static_cast<size_t>(m.before)];
    const Eigen::Vector3d ray = move.g.left.PixelToRay({px.x, px.y});
    precise += (p - ray * (kDepth / ray.z())).norm() < 0.002 &&
               (p - back * move.after.world[static_cast<size_t>(m.after)]).norm() < 0.004;
  }
  EXPECT_EQ(at_existing, r.at_existing_points);
  EXPECT_GE(precise, 0.95 * r.found) << precise << " of " << r.found << " on the plane, where the motion puts them";
}

TEST(ConfirmFoundBefore, FindsNothingWhereAWrongMotionPutsThePoints) {
  DetectedBothWays move;
  ASSERT_TRUE(move.report.validated) << move.report.reason;
  move.report.motion = Eigen::Translation3d(0.015, 0, 0) * move.report.motion;  // 13 px beside it
  const size_t confirmed = move.report.confirmed.size();
  const ImageTrackingReport r = ConfirmFoundBefore({&move.after, move.g}, move.g, move.before, StereoMatchOptions{},
                                                   ImageTrackingOptions{}, move.report);
  EXPECT_GE(r.looked_for, 100);
  EXPECT_LE(r.found, 0.02 * r.looked_for) << r.found << " of " << r.looked_for;
  EXPECT_EQ(move.report.confirmed.size(), confirmed + static_cast<size_t>(r.found));
}

TEST(ConfirmFoundBefore, LooksOnlyNearTheConfirmedPoints) {
  DetectedBothWays move;
  ASSERT_TRUE(move.report.validated) << move.report.reason;
  // One confirmed point left: only the points within backward_radius of it are looked for.
  move.report.confirmed.resize(1);
  const Eigen::Vector3d anchor = move.after.world[static_cast<size_t>(move.report.confirmed[0].after)];
  ImageTrackingOptions options;
  options.backward_radius = 0.01;
  int near = 0;
  for (const Eigen::Vector3d& p : move.after.world) near += (p - anchor).norm() <= options.backward_radius;
  const ImageTrackingReport r =
      ConfirmFoundBefore({&move.after, move.g}, move.g, move.before, StereoMatchOptions{}, options, move.report);
  EXPECT_LT(near, static_cast<int>(move.after.size()) / 4);
  EXPECT_LE(r.looked_for, near - 1);
  for (size_t k = 1; k < move.report.confirmed.size(); ++k)
    EXPECT_LE((move.after.world[static_cast<size_t>(move.report.confirmed[k].after)] - anchor).norm(),
              options.backward_radius);
}

}  // namespace
}  // namespace saccade
