// What a session stores: per representation, each validated view and the accumulation; and a
// segment's mask carried from one camera into another.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>

#include "engine/session/learned_views.h"
#include "engine/session/object_views.h"
#include "tests/support/feature_clouds.h"

namespace saccade {
namespace {

LearnedView View(int step, const std::vector<int>& ids, cv::Vec3b colour, std::vector<float> hue) {
  LearnedView v;
  v.step = step;
  v.feature_ids = ids;
  v.descriptors = cv::Mat::zeros(static_cast<int>(ids.size()), 128, CV_32F);
  for (size_t i = 0; i < ids.size(); ++i) {
    v.image.emplace_back(1.f, 2.f);
    v.in_object.emplace_back(0.f, 0.f, 0.f);
    v.colour.push_back(colour);
  }
  v.hue = std::move(hue);
  v.thumbnail = cv::Mat(4, 4, CV_8UC3, cv::Scalar(step, step, step));
  return v;
}

TEST(LearnedViews, EachValidatedViewAndTheAccumulationAreStoredPerRepresentation) {
  LearnedObject object;
  const FeatureCloud a = test::RandomCloud(6, 1), b = test::RandomCloud(6, 2);
  std::vector<FeatureMatch> all;
  for (int i = 0; i < 6; ++i) all.push_back({i, i, 0});
  AccumulatedObject& rbmf = object.representations[static_cast<size_t>(Representation::kFovealRbmf)];
  rbmf.Add(a, b, all, Isometry3d::Identity(), Isometry3d::Identity(), 1);
  auto& views = object.views[static_cast<size_t>(Representation::kFovealRbmf)];
  views.push_back(View(1, {0, 1, 2, 3}, {10, 20, 30}, {1.0f, 0.0f}));
  views.push_back(View(2, {2, 3, 4, 5}, {40, 50, 60}, {0.0f, 1.0f}));

  const std::vector<LearnedView> accumulated = AccumulatedViews(object, Representation::kFovealRbmf);
  ASSERT_EQ(accumulated.size(), 1u);  // of the one kind of view it has
  const LearnedView& acc = accumulated[0];
  EXPECT_EQ(acc.step, 2);
  ASSERT_EQ(acc.descriptors.rows, static_cast<int>(rbmf.size()));
  EXPECT_EQ(cv::norm(acc.descriptors, b.descriptors, cv::NORM_INF), 0);  // the latest observations
  // Each feature's colour comes from the latest view it was seen in.
  EXPECT_EQ(acc.colour[0], cv::Vec3b(10, 20, 30));
  EXPECT_EQ(acc.colour[3], cv::Vec3b(40, 50, 60));
  EXPECT_EQ(acc.hue, (std::vector<float>{0.5f, 0.5f}));  // the mean of the views'
  EXPECT_EQ(acc.thumbnail.at<cv::Vec3b>(0, 0), cv::Vec3b(2, 2, 2));
  EXPECT_TRUE(AccumulatedViews(object, Representation::kPeripheral).empty());

  const auto records = SessionViewRecords(object, 7);
  ASSERT_EQ(records.size(), 3u);  // two views and the accumulation, of the one representation with views
  for (const auto& r : records) {
    EXPECT_EQ(r.representation, "foveal_rbmf");
    EXPECT_EQ(r.session, 7);
  }
  EXPECT_FALSE(records[0].accumulated);
  EXPECT_EQ(records[1].step, 2);
  EXPECT_TRUE(records[2].accumulated);
  EXPECT_EQ(records[2].features(), 6);
}

TEST(LearnedViews, APlainObjectsSegmentsTogetherHoldEveryGridPointAndTheirMeanHue) {
  // Segment views have no confirmed features (ids -1): together they are what is recognised of a
  // plain object after a move, and its accumulation stores them beside any accumulated features.
  LearnedView a = View(1, {-1, -1, -1}, {10, 20, 30}, {0.6f, 0.4f}), b = View(2, {-1, -1}, {40, 50, 60}, {0.0f, 1.0f});
  a.segment = b.segment = true;
  a.descriptors.row(0).setTo(1.0f);
  b.descriptors.row(1).setTo(2.0f);
  const LearnedView together = UnionOfViews({&a, &b});
  EXPECT_TRUE(together.segment);
  EXPECT_EQ(together.step, 2);
  ASSERT_EQ(together.descriptors.rows, 5);
  EXPECT_EQ(together.descriptors.at<float>(0, 0), 1.0f);
  EXPECT_EQ(together.descriptors.at<float>(4, 0), 2.0f);
  EXPECT_EQ(together.feature_ids, (std::vector<int>{-1, -1, -1, -1, -1}));
  ASSERT_EQ(together.colour.size(), 5u);
  EXPECT_EQ(together.colour[4], cv::Vec3b(40, 50, 60));
  ASSERT_EQ(together.hue.size(), 2u);
  EXPECT_FLOAT_EQ(together.hue[0], 0.3f);
  EXPECT_FLOAT_EQ(together.hue[1], 0.7f);

  LearnedObject object;
  object.views[static_cast<size_t>(Representation::kFovealSff)] = {a, b};
  const std::vector<LearnedView> stored = AccumulatedViews(object, Representation::kFovealSff);
  ASSERT_EQ(stored.size(), 1u);
  EXPECT_EQ(stored[0].descriptors.rows, 5);
  EXPECT_EQ(cv::norm(stored[0].descriptors, together.descriptors, cv::NORM_INF), 0);
  EXPECT_EQ(stored[0].hue, together.hue);
}

TEST(LearnedViews, AnObjectWithViewsOfBothKindsStoresOneAccumulationOfEach) {
  // Its confirmed features and its segments' grids are two descriptions, each compared with the
  // views of its own kind: neither is mixed into the other's histograms.
  LearnedObject object;
  const FeatureCloud a = test::RandomCloud(4, 1), b = test::RandomCloud(4, 2);
  std::vector<FeatureMatch> all;
  for (int i = 0; i < 4; ++i) all.push_back({i, i, 0});
  object.representations[static_cast<size_t>(Representation::kFovealRbmf)].Add(a, b, all, Isometry3d::Identity(),
                                                                               Isometry3d::Identity(), 1);
  LearnedView features = View(1, {0, 1, 2, 3}, {10, 20, 30}, {1.0f, 0.0f});
  LearnedView segment = View(2, {-1, -1, -1}, {40, 50, 60}, {0.0f, 1.0f});
  segment.segment = true;
  object.views[static_cast<size_t>(Representation::kFovealRbmf)] = {features, segment};

  const std::vector<LearnedView> stored = AccumulatedViews(object, Representation::kFovealRbmf);
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_FALSE(stored[0].segment);
  EXPECT_EQ(stored[0].descriptors.rows, 4);
  EXPECT_EQ(stored[0].hue, (std::vector<float>{1.0f, 0.0f}));  // the feature views' hue alone
  EXPECT_TRUE(stored[1].segment);
  EXPECT_EQ(stored[1].descriptors.rows, 3);
  EXPECT_EQ(stored[1].hue, (std::vector<float>{0.0f, 1.0f}));
  EXPECT_EQ(stored[1].thumbnail.at<cv::Vec3b>(0, 0), cv::Vec3b(2, 2, 2));

  const auto records = SessionViewRecords(object, 3);
  ASSERT_EQ(records.size(), 4u);  // two views and two accumulations
  EXPECT_EQ(std::count_if(records.begin(), records.end(), [](const ViewRecord& r) { return r.accumulated; }), 2);
}

// A camera at `position` looking along the world's +x (z up), of focal length `f` pixels.
StereoGeometry LookingAlongX(const Eigen::Vector3d& position, double f) {
  StereoGeometry g;
  g.left = PinholeCamera(CameraIntrinsics{640, 480, f, f, 320, 240, {}});
  Eigen::Matrix3d world_from_camera;
  world_from_camera.col(0) = -Eigen::Vector3d::UnitY();  // the image's x: to the right
  world_from_camera.col(1) = -Eigen::Vector3d::UnitZ();  // the image's y: down
  world_from_camera.col(2) = Eigen::Vector3d::UnitX();   // the line of sight
  g.world_from_left.linear() = world_from_camera;
  g.world_from_left.translation() = position;
  return g;
}

TEST(CarryMask, PutsTheMaskWhereItsPlaneProjectsInTheOtherCamera) {
  // A fovea and a periphery of one posture, 5 cm apart, the periphery at a third of the focal
  // length; the mask is a square at the fovea's centre, on the upright plane a metre away.
  const StereoGeometry fovea = LookingAlongX({0, 0, 0.5}, 1500), periphery = LookingAlongX({0, 0.05, 0.5}, 500);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ(), at(1.0, 0, 0.5);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  cv::rectangle(mask, cv::Rect(290, 210, 60, 60), cv::Scalar(255), cv::FILLED);
  const cv::Mat carried = CarryMask(mask, fovea, periphery, up, at);
  ASSERT_EQ(carried.size(), cv::Size(640, 480));
  // The square's centre is the fixation, a metre away: the periphery, 5 cm to the fovea's left,
  // sees it 25 px right of its centre, and the square's 60 px side as 20 px.
  const cv::Moments m = cv::moments(carried, true);
  EXPECT_NEAR(m.m10 / m.m00, 320 + 500 * 0.05, 1.0);
  EXPECT_NEAR(m.m01 / m.m00, 240, 1.0);
  EXPECT_NEAR(m.m00, 20.0 * 20.0, 0.25 * 400);
  // A mask of nothing carries nothing.
  EXPECT_TRUE(CarryMask(cv::Mat::zeros(480, 640, CV_8U), fovea, periphery, up, at).empty());
}

}  // namespace
}  // namespace saccade
