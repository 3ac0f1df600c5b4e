// Accumulation of confirmed features over moves: tracks continue by index, lost features found
// again merge by position and descriptor, views record what each move contributed.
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

TEST(Accumulation, RejectsMatchesOutsideTheClouds) {
  const FeatureCloud a = RandomCloud(3, 4);
  AccumulatedObject object;
  EXPECT_THROW(object.Add(a, a, {{0, 7, 0}}, Isometry3d::Identity(), Isometry3d::Identity(), 1), std::out_of_range);
  EXPECT_THROW(AccumulatedObject({-1, 250}), std::invalid_argument);
}

}  // namespace
}  // namespace saccade
