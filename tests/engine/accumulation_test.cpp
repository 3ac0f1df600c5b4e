// Accumulation of confirmed features over moves: tracks continue by index, lost features found
// again merge by position and descriptor or are looked for where the object's pose puts them,
// views record what each move contributed.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "engine/validation/accumulation.h"
#include "tests/support/feature_clouds.h"

namespace saccade {
namespace {

using test::RandomCloud;

TEST(Accumulation, AFeatureFollowedOverMovesIsCountedOnce) {
  const FeatureCloud a = RandomCloud(10, 1);
  // The same ten features, listed in reverse order after each move.
  FeatureCloud b = a, c = a;
  for (int i = 0; i < 10; ++i) {
    a.descriptors.row(i).copyTo(b.descriptors.row(9 - i));
    b.world[static_cast<size_t>(9 - i)] = a.world[static_cast<size_t>(i)];
  }
  c = a;
  std::vector<FeatureMatch> ab, bc;
  for (int i = 0; i < 10; ++i) ab.push_back({i, 9 - i, 0});
  for (int i = 0; i < 6; ++i) bc.push_back({9 - i, i, 0});  // six of them confirmed again
  AccumulatedObject object;
  object.Add(a, b, ab, Isometry3d::Identity(), Isometry3d::Identity(), 1);
  EXPECT_EQ(object.size(), 10u);
  object.Add(b, c, bc, Isometry3d::Identity(), Isometry3d::Identity(), 2);
  EXPECT_EQ(object.size(), 10u) << "the six were the same features";
  int three = 0;
  for (const auto& f : object.Features()) three += f.observations == 3;
  EXPECT_EQ(three, 6);
  // Views: 0 (before the first move) and 1 have all ten, view 2 six.
  ASSERT_EQ(object.Views().size(), 3u);
  EXPECT_EQ(object.Views()[0].view, 0);
  EXPECT_EQ(object.Views()[0].features.size(), 10u);
  EXPECT_EQ(object.Views()[2].features.size(), 6u);
  EXPECT_EQ(object.TrackedPoints(), (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

TEST(Accumulation, PositionsAreKeptInTheObjectsFrameAndLostFeaturesMergeWhenFoundAgain) {
  const FeatureCloud a = RandomCloud(5, 2);
  // The object moved 5 cm along y: the "after" cloud holds the moved points.
  Isometry3d motion = Isometry3d::Identity();
  motion.translation() = Eigen::Vector3d(0, 0.05, 0);
  FeatureCloud b = a;
  for (auto& p : b.world) p = motion * p;
  std::vector<FeatureMatch> ab;
  for (int i = 0; i < 5; ++i) ab.push_back({i, i, 0});
  AccumulatedObject object;
  object.Add(a, b, ab, Isometry3d::Identity(), motion.inverse(), 1);
  ASSERT_EQ(object.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_LT((object.Features()[i].in_object - a.world[i]).norm(), 1e-12);
  // The track is lost (a cloud in which nothing is tracked); the features turn up again.
  object.Reindex({});
  EXPECT_TRUE(object.TrackedPoints().empty());
  object.Add(b, b, ab, motion.inverse(), motion.inverse(), 2);
  EXPECT_EQ(object.size(), 5u) << "same place in the object's frame, same descriptors: the same features";
  // Another descriptor at the same place is another feature.
  FeatureCloud other = RandomCloud(5, 3);
  for (size_t i = 0; i < 5; ++i) other.world[i] = b.world[i];
  object.Reindex({});
  object.Add(other, other, ab, motion.inverse(), motion.inverse(), 3);
  EXPECT_EQ(object.size(), 10u);
}

TEST(Accumulation, DistinctPointsOfOneViewAreDistinctFeaturesHoweverCloseAndAlike) {
  // Neighbouring corners of a texture: points 2 mm apart (within the merge radius) with nearly
  // the same descriptor, one tracked from the move before and the others new.
  FeatureCloud a = RandomCloud(4, 4);
  for (int i = 1; i < 4; ++i) {
    a.world[static_cast<size_t>(i)] = a.world[0] + Eigen::Vector3d(0, 0.002 * i, 0);
    a.descriptors.row(0).copyTo(a.descriptors.row(i));
    a.descriptors.at<float>(i, 0) += static_cast<float>(i);
  }
  AccumulatedObject object;
  ASSERT_GT(AccumulationOptions{}.merge_radius, 0.002);
  object.Add(a, a, {{0, 0, 0}}, Isometry3d::Identity(), Isometry3d::Identity(), 1);
  ASSERT_EQ(object.size(), 1u);
  std::vector<FeatureMatch> all;
  for (int i = 0; i < 4; ++i) all.push_back({i, i, 0});
  object.Add(a, a, all, Isometry3d::Identity(), Isometry3d::Identity(), 2);
  EXPECT_EQ(object.size(), 4u) << "the tracked point keeps its feature, each other point starts its own";
  EXPECT_EQ(object.TrackedPoints(), (std::vector<int>{0, 1, 2, 3}));
  // The same four seen again without their tracks: each finds its own feature again.
  object.Reindex({});
  object.Add(a, a, all, Isometry3d::Identity(), Isometry3d::Identity(), 3);
  EXPECT_EQ(object.size(), 4u);
  for (const auto& f : object.Features()) EXPECT_EQ(f.observations, f.first_view == 0 ? 4 : 3);
}

/// `cloud` with its points spread 3 cm apart (a guided match's gate is a few millimetres).
FeatureCloud Spread(FeatureCloud cloud) {
  for (auto& p : cloud.world) p = Eigen::Vector3d(p.x(), 3 * p.y(), p.z());
  return cloud;
}

TEST(Accumulation, LostFeaturesAreFoundAgainWhereTheObjectsPosePutsThem) {
  const FeatureCloud a = Spread(RandomCloud(10, 5));
  Isometry3d motion = Isometry3d::Identity();
  motion.translation() = Eigen::Vector3d(0.02, 0.06, 0);
  motion.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // After the move: features 0-8 of the object where the motion put them (3 mm of depth noise,
  // descriptors a little changed), in another order; feature 9 left the view, and at its place
  // stands something else; a look-alike of feature 5 stands 5 cm from it.
  FeatureCloud b;
  b.descriptors.create(0, 128, CV_32F);
  auto add = [&b](const Eigen::Vector3d& p, const cv::Mat& d) {
    b.world.push_back(p);
    b.in_camera.push_back(p);
    b.image.emplace_back(static_cast<float>(b.image.size()), 1.f);
    b.descriptors.push_back(d);
  };
  const FeatureCloud noise = RandomCloud(12, 6);
  for (int i = 8; i >= 0; --i) {
    cv::Mat d = a.descriptors.row(i) + 0.15 * noise.descriptors.row(i);
    add(motion * a.world[static_cast<size_t>(i)] + Eigen::Vector3d(0, 0, 0.003), d);
  }
  add(motion * a.world[9], noise.descriptors.row(9).clone());
  add(motion * a.world[5] + Eigen::Vector3d(0.05, 0, 0), a.descriptors.row(5).clone());
  // The move confirmed features 0-3 only (the others' matches were refused).
  std::vector<FeatureMatch> all, first_four;
  for (int i = 0; i < 10; ++i) all.push_back({i, i, 0});
  AccumulatedObject object;
  object.Add(a, a, all, Isometry3d::Identity(), Isometry3d::Identity(), 1);  // the object's ten features
  for (int i = 0; i < 4; ++i) first_four.push_back({i, 8 - i, 0});
  object.Add(a, b, first_four, Isometry3d::Identity(), motion.inverse(), 2);
  ASSERT_EQ(object.Tracked().size(), 4u);

  const GuidedMatchOptions gate{true, 0.008, 300, 0.9};
  EXPECT_EQ(object.Reacquire(b, motion, gate, 2), 5) << "features 4-8: feature 9 is not in the view";
  EXPECT_EQ(object.size(), 10u) << "found again, not new";
  for (const auto& [point, id] : object.Tracked())
    EXPECT_EQ(point, 8 - id) << "feature " << id << " found at the point of another feature";
  EXPECT_EQ(object.Reacquire(b, motion, gate, 2), 0) << "every feature in the view is tracked already";
  // Under a wrong pose (20 cm off) nothing is where the features are looked for.
  AccumulatedObject other;
  other.Add(a, a, all, Isometry3d::Identity(), Isometry3d::Identity(), 1);
  other.Reindex({});
  Isometry3d off = motion;
  off.translation() += Eigen::Vector3d(0.2, 0, 0);
  EXPECT_EQ(other.Reacquire(b, off, gate, 1), 0);
  // Disabled: nothing.
  other.Reindex({});
  EXPECT_EQ(other.Reacquire(b, motion, {false, 0.008, 300, 0.9}, 1), 0);
  EXPECT_EQ(other.Reacquire(b, motion, gate, 1), 9) << "the nine in the view (the look-alike is 5 cm off)";
}

TEST(Accumulation, RejectsMatchesOutsideTheClouds) {
  const FeatureCloud a = RandomCloud(3, 4);
  AccumulatedObject object;
  EXPECT_THROW(object.Add(a, a, {{0, 7, 0}}, Isometry3d::Identity(), Isometry3d::Identity(), 1), std::out_of_range);
  EXPECT_THROW(AccumulatedObject({-1, 250}), std::invalid_argument);
}

}  // namespace
}  // namespace saccade
