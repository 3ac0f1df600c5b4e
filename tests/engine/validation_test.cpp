// Validation filters on synthetic clouds with known ground truth: an object that moves rigidly,
// a static background, descriptor noise and false matches.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "engine/validation/validation.h"

namespace saccade {
namespace {

struct Scene {
  FeatureCloud before, after;
  std::vector<char> on_object;  // per point of `before`
  Isometry3d motion = Isometry3d::Identity();
};

cv::Mat RandomDescriptor(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0, 60);
  cv::Mat d(1, 128, CV_32F);
  for (int k = 0; k < 128; ++k) d.at<float>(0, k) = u(rng);
  return d;
}

/// 60 object points in a 12 cm box at 1 m, 120 static background points; the object moves by
/// `motion`; the camera (identity in the world) moves by `camera_motion` between the views.
/// With `at_pivot` > 0, that many background points stand on the vertical line that the planar
/// motion leaves in place (its pivot), where a static neighbour fits the motion without moving.
Scene MakeScene(const Isometry3d& motion, const Isometry3d& world_from_camera_after, unsigned seed, int at_pivot = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> obj(-0.06, 0.06), bg(-0.5, 0.5), noise(-0.001, 0.001);
  Scene s;
  s.motion = motion;
  const Eigen::Vector3d centre(1.0, 0.0, 0.1);
  std::vector<Eigen::Vector3d> points;
  // Coordinates are drawn in turn, the last first: the order of a call's arguments is unspecified
  // (GCC and clang differ), and the scene must not depend on the compiler.
  auto draw = [&rng](auto& dx, auto& dy, auto& dz) {
    const double z = dz(rng), y = dy(rng), x = dx(rng);
    return Eigen::Vector3d(x, y, z);
  };
  for (int i = 0; i < 60; ++i) {
    points.push_back(centre + draw(obj, obj, obj));
    s.on_object.push_back(1);
  }
  Eigen::Vector2d pivot(0, 0);
  if (at_pivot > 0) {
    const Eigen::Matrix2d a = Eigen::Matrix2d::Identity() - motion.linear().topLeftCorner<2, 2>();
    pivot = a.inverse() * motion.translation().head<2>();
  }
  for (int i = 0; i < 120; ++i) {
    if (i >= 20 && i < 20 + at_pivot) {  // (the first ten get false matches below)
      const Eigen::Vector3d d = draw(noise, noise, bg);
      points.push_back(Eigen::Vector3d(pivot.x() + 0.1 * d.x(), pivot.y() + 0.1 * d.y(), 0.3 * d.z() + 0.2));
    } else {
      const Eigen::Vector3d d = draw(bg, bg, bg);
      points.push_back(Eigen::Vector3d(1.5 + 0.2 * d.x(), d.y(), 0.4 * d.z() + 0.2));
    }
    s.on_object.push_back(0);
  }
  s.before.descriptors.create(static_cast<int>(points.size()), 128, CV_32F);
  s.after.descriptors.create(static_cast<int>(points.size()), 128, CV_32F);
  std::normal_distribution<float> dnoise(0, 2);
  for (size_t i = 0; i < points.size(); ++i) {
    const cv::Mat d = RandomDescriptor(rng);
    d.copyTo(s.before.descriptors.row(static_cast<int>(i)));
    cv::Mat d2 = d.clone();
    for (int k = 0; k < 128; ++k) d2.at<float>(0, k) += dnoise(rng);
    // The after cloud lists the points in reverse order, so indices differ.
    const size_t j = points.size() - 1 - i;
    d2.copyTo(s.after.descriptors.row(static_cast<int>(j)));
    s.before.world.push_back(points[i]);
    s.before.in_camera.push_back(points[i]);  // camera at the world origin before
    s.before.image.emplace_back(0.f, 0.f);
  }
  s.after.world.resize(points.size());
  s.after.in_camera.resize(points.size());
  s.after.image.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const size_t j = points.size() - 1 - i;
    const Eigen::Vector3d moved = (s.on_object[i] ? motion * points[i] : points[i]) + draw(noise, noise, noise);
    s.after.world[j] = moved;
    s.after.in_camera[j] = world_from_camera_after.inverse() * moved;
  }
  // Ten false matches: after-descriptors of ten background points swapped with object ones.
  for (int k = 0; k < 10; ++k) {
    const int a = static_cast<int>(points.size()) - 1 - k, b = static_cast<int>(points.size()) - 1 - (60 + k);
    cv::Mat tmp = s.after.descriptors.row(a).clone();
    s.after.descriptors.row(b).copyTo(s.after.descriptors.row(a));
    tmp.copyTo(s.after.descriptors.row(b));
  }
  return s;
}

Isometry3d Push() {
  Isometry3d m = Isometry3d::Identity();
  // 15 degrees about the vertical through the object, then 6 cm sideways.
  const Eigen::Vector3d c(1.0, 0.0, 0.1);
  m.linear() = Eigen::AngleAxisd(0.26, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.translation() = c - m.linear() * c + Eigen::Vector3d(0.0, 0.06, 0.0);
  return m;
}

TEST(RigidBodyMotionFilter, ConfirmsTheObjectFeaturesOfAHypothesisSpanningTwoThingsAndFindsCandidates) {
  const Scene s = MakeScene(Push(), Isometry3d::Identity(), 1);
  // The hypothesis: 40 of the object's points and 20 of the background's.
  std::vector<int> hypothesis;
  for (int i = 0; i < 40; ++i) hypothesis.push_back(i);
  for (int i = 60; i < 80; ++i) hypothesis.push_back(i);
  const ValidationReport r =
      ValidateHypothesis(s.before, hypothesis, s.after, ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), {});
  ASSERT_TRUE(r.validated) << r.reason;
  int correct = 0;
  for (const auto& m : r.confirmed) correct += s.on_object[static_cast<size_t>(m.before)];
  EXPECT_EQ(correct, static_cast<int>(r.confirmed.size())) << "a background feature was confirmed";
  EXPECT_GE(r.confirmed.size(), 30u);  // of 40, less the ones with swapped descriptors
  // The motion is recovered.
  double error = 0;
  for (int i = 0; i < 60; ++i) error += (r.motion * s.before.world[i] - s.motion * s.before.world[i]).norm() / 60;
  EXPECT_LT(error, 0.002) << "metres, mean over the object's points";
  EXPECT_LT(Eigen::AngleAxisd(r.motion.linear().transpose() * s.motion.linear()).angle(), 0.01);
  // Candidates: object points outside the hypothesis (40..59) that moved with it.
  int candidates_on_object = 0;
  for (const auto& m : r.candidates) {
    EXPECT_GE(m.before, 40);
    candidates_on_object += s.on_object[static_cast<size_t>(m.before)];
  }
  EXPECT_EQ(candidates_on_object, static_cast<int>(r.candidates.size()));
  EXPECT_GE(r.candidates.size(), 15u);
}

TEST(RigidBodyMotionFilter, AStaticNeighbourAtThePivotOfThePushIsNoCandidate) {
  // Ten static points on the vertical line about which the push turns the object: the motion
  // maps them onto themselves, yet they did not move.
  const Scene s = MakeScene(Push(), Isometry3d::Identity(), 6, 10);
  std::vector<int> hypothesis;
  for (int i = 0; i < 40; ++i) hypothesis.push_back(i);
  const ValidationReport r =
      ValidateHypothesis(s.before, hypothesis, s.after, ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), {});
  ASSERT_TRUE(r.validated) << r.reason;
  for (const auto& m : r.candidates) EXPECT_TRUE(s.on_object[static_cast<size_t>(m.before)]) << m.before;
  for (const auto& m : r.confirmed) EXPECT_TRUE(s.on_object[static_cast<size_t>(m.before)]) << m.before;
  EXPECT_GE(r.candidates.size(), 10u);
}

TEST(RigidBodyMotionFilter, DoesNotValidateWhenNothingMoved) {
  const Scene s = MakeScene(Isometry3d::Identity(), Isometry3d::Identity(), 2);
  std::vector<int> hypothesis;
  for (int i = 0; i < 60; ++i) hypothesis.push_back(i);
  const ValidationReport r =
      ValidateHypothesis(s.before, hypothesis, s.after, ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), {});
  EXPECT_FALSE(r.validated);
  EXPECT_NE(r.reason.find("move"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.confirmed.empty());
}

TEST(StaticFeatureFilter, ConfirmsWhatMovedBesidesTheKnownChangeOfViewpoint) {
  // The camera turns 8 degrees and shifts 2 cm between the views (a saccade); the background is
  // static, so it moves only by that change of viewpoint, which the filter undoes.
  Isometry3d world_from_camera_after = Isometry3d::Identity();
  world_from_camera_after.linear() = Eigen::AngleAxisd(0.14, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  world_from_camera_after.translation() = Eigen::Vector3d(0.0, 0.02, 0.0);
  const Scene s = MakeScene(Push(), world_from_camera_after, 3);
  const Isometry3d after_from_before = world_from_camera_after.inverse();  // camera before = world
  std::vector<int> all;
  for (size_t i = 0; i < s.before.size(); ++i) all.push_back(static_cast<int>(i));
  const ValidationReport r =
      ValidateHypothesis(s.before, all, s.after, ValidationFilter::kStaticFeature, after_from_before, {});
  ASSERT_TRUE(r.validated) << r.reason;
  int correct = 0;
  for (const auto& m : r.confirmed) correct += s.on_object[static_cast<size_t>(m.before)];
  EXPECT_EQ(correct, static_cast<int>(r.confirmed.size()));
  EXPECT_GE(r.confirmed.size(), 45u);
  // Without the change of viewpoint every background feature would seem to move (by 10-25 cm,
  // beyond max_motion; with a bound that admits it, they would all be confirmed).
  ValidationOptions loose;
  loose.max_motion = 1.0;
  const ValidationReport naive =
      ValidateHypothesis(s.before, all, s.after, ValidationFilter::kStaticFeature, Isometry3d::Identity(), loose);
  EXPECT_GT(naive.confirmed.size(), r.confirmed.size() + 50);
  // Nothing moved: not validated.
  const Scene still = MakeScene(Isometry3d::Identity(), world_from_camera_after, 4);
  const ValidationReport none =
      ValidateHypothesis(still.before, all, still.after, ValidationFilter::kStaticFeature, after_from_before, {});
  EXPECT_FALSE(none.validated);
  EXPECT_NE(none.reason.find("nothing moved"), std::string::npos) << none.reason;
}

TEST(StaticFeatureFilter, FindsUnderTheMotionOfWhatMovedTheFeaturesThatLookAlikesHidFromTheRatioTest) {
  const Scene base = MakeScene(Push(), Isometry3d::Identity(), 5);
  // 30 of the object's features get a look-alike in the background after the move (a repeated
  // print): the global ratio test refuses each of them.
  Scene s = base;
  std::mt19937 rng(6);
  std::normal_distribution<float> noise(0, 1);
  const int n = static_cast<int>(s.before.size());
  for (int k = 0; k < 30; ++k) {
    const int object_after = n - 1 - (20 + k), background_after = n - 1 - (100 + k);
    cv::Mat twin = s.after.descriptors.row(object_after).clone();
    for (int c = 0; c < twin.cols; ++c) twin.at<float>(0, c) += noise(rng);
    twin.copyTo(s.after.descriptors.row(background_after));
  }
  std::vector<int> all;
  for (int i = 0; i < n; ++i) all.push_back(i);
  auto on_object = [&](const ValidationReport& r) {
    int correct = 0;
    for (const auto& m : r.confirmed) correct += s.on_object[static_cast<size_t>(m.before)];
    return correct;
  };
  const ValidationReport plain =
      ValidateHypothesis(s.before, all, s.after, ValidationFilter::kStaticFeature, Isometry3d::Identity(), {});
  ASSERT_TRUE(plain.validated) << plain.reason;
  EXPECT_LE(plain.confirmed.size(), 30u);
  ValidationOptions guided;
  guided.guided = {true, 0.004, 350, 0.9};
  const ValidationReport r =
      ValidateHypothesis(s.before, all, s.after, ValidationFilter::kStaticFeature, Isometry3d::Identity(), guided);
  ASSERT_TRUE(r.validated) << r.reason;
  EXPECT_EQ(on_object(r), static_cast<int>(r.confirmed.size())) << "only what moved is confirmed";
  EXPECT_GE(r.confirmed.size(), plain.confirmed.size() + 25);
}

TEST(RigidBodyMotionFilter, IgnoresDisplacementsBeyondTheLargestPush) {
  // A "motion" of 40 cm (look-alike texture elsewhere, not a teacher's push) is not validated.
  Isometry3d far = Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(0.0, 0.4, 0.0);
  const Scene s = MakeScene(far, Isometry3d::Identity(), 7);
  std::vector<int> hypothesis;
  for (int i = 0; i < 60; ++i) hypothesis.push_back(i);
  const ValidationReport r =
      ValidateHypothesis(s.before, hypothesis, s.after, ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), {});
  EXPECT_FALSE(r.validated);
  ValidationOptions loose;
  loose.max_motion = 0.5;
  EXPECT_TRUE(ValidateHypothesis(s.before, hypothesis, s.after, ValidationFilter::kRigidBodyMotion,
                                 Isometry3d::Identity(), loose)
                  .validated);
}

TEST(RigidBodyMotionFilter, FindsTheMotionOfAFewFeaturesAmongAStaticCloud) {
  // The whole foveal cloud is the hypothesis: 12 moved features among 600 static ones. Static
  // matches are left out of RANSAC's samples, else 3 moved ones would almost never be drawn.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  FeatureCloud before, after;
  const Isometry3d push = Push();
  const int n = 612;
  before.descriptors.create(n, 128, CV_32F);
  after.descriptors.create(n, 128, CV_32F);
  for (int i = 0; i < n; ++i) {
    // In turn, the last coordinate first (the order of a call's arguments is unspecified).
    const double uz = i < 12 ? u(rng) : 0.0, uy = u(rng), ux = u(rng);
    const Eigen::Vector3d p =
        i < 12 ? Eigen::Vector3d(1.0 + 0.1 * ux, 0.1 * uy, 0.1 + 0.1 * uz) : Eigen::Vector3d(1.2 + ux, uy, 0.0);
    const Eigen::Vector3d q = i < 12 ? push * p : p;
    before.world.push_back(p);
    before.in_camera.push_back(p);
    before.image.emplace_back(0.f, 0.f);
    after.world.push_back(q);
    after.in_camera.push_back(q);
    after.image.emplace_back(0.f, 0.f);
    RandomDescriptor(rng).copyTo(before.descriptors.row(i));
    before.descriptors.row(i).copyTo(after.descriptors.row(i));
  }
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[static_cast<size_t>(i)] = i;
  const ValidationReport r =
      ValidateHypothesis(before, all, after, ValidationFilter::kRigidBodyMotion, Isometry3d::Identity(), {});
  ASSERT_TRUE(r.validated) << r.reason;
  EXPECT_EQ(r.confirmed.size(), 12u);
  for (const auto& m : r.confirmed) EXPECT_LT(m.before, 12);
}

TEST(RigidBodyMotionFilter, OverCandidatesConfirmsTheInliersThatGuidedMatchingRefusesForALookAlikeNeighbour) {
  // A peripheral hypothesis at a metre: 6 features in a 4 cm box, pushed 6 cm. After the push each
  // has a look-alike 7 mm from it (inside the 1 cm gate) whose descriptor is nearly as close as
  // its own (distance ratio 0.83), so the ratio test of guided matching under the motion refuses
  // every one. The true matches are the best candidates and inliers of the motion found: they
  // are the features that move with it.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  const Isometry3d push = Push();
  const int n = 6, background = 40;
  FeatureCloud before, after;
  before.descriptors.create(n + background, 128, CV_32F);
  after.descriptors.create(2 * n + background, 128, CV_32F);
  auto add = [](FeatureCloud& c, const Eigen::Vector3d& p) {
    c.world.push_back(p);
    c.in_camera.push_back(p);
    c.image.emplace_back(0.f, 0.f);
  };
  // Each descriptor entry changed by +-step: a distance of step * sqrt(128).
  auto changed = [](const cv::Mat& d, float step) {
    cv::Mat out = d.clone();
    for (int k = 0; k < out.cols; ++k) out.at<float>(0, k) += k % 2 ? step : -step;
    return out;
  };
  for (int i = 0; i < n + background; ++i) {
    const double z = u(rng), y = u(rng), x = u(rng);  // in turn (argument order is unspecified)
    const Eigen::Vector3d p =
        i < n ? Eigen::Vector3d(1.0 + x, y, 0.1 + z) : Eigen::Vector3d(1.4 + 10 * x, 10 * y, 0.1 + 5 * z);  // static
    add(before, p);
    RandomDescriptor(rng).copyTo(before.descriptors.row(i));
    add(after, i < n ? push * p : p);
    changed(before.descriptors.row(i), 2.0f).copyTo(after.descriptors.row(i));
  }
  for (int i = 0; i < n; ++i) {  // the look-alikes, after the true points
    add(after, after.world[static_cast<size_t>(i)] + Eigen::Vector3d(0.0, 0.0, 0.007));
    changed(before.descriptors.row(i), -2.4f).copyTo(after.descriptors.row(n + background + i));
  }
  ValidationOptions options;
  options.candidates_per_feature = 3;
  options.min_confirmed = 4;
  std::vector<int> hypothesis(n);
  for (int i = 0; i < n; ++i) hypothesis[static_cast<size_t>(i)] = i;
  const ValidationReport r = ValidateHypothesis(before, hypothesis, after, ValidationFilter::kRigidBodyMotion,
                                                Isometry3d::Identity(), options);
  ASSERT_TRUE(r.validated) << r.reason;
  EXPECT_EQ(r.confirmed.size(), static_cast<size_t>(n));
  for (const auto& m : r.confirmed) EXPECT_EQ(m.after, m.before) << "the true point, not its look-alike";
  EXPECT_LT((r.motion * Eigen::Vector3d(1.0, 0.0, 0.1) - push * Eigen::Vector3d(1.0, 0.0, 0.1)).norm(), 0.005);
  EXPECT_TRUE(r.candidates.empty()) << "the static background follows no push";
}

TEST(OffTheTable, ThePlaneOfTheCloudsTablePointsAndNoConfirmedFeatureOnIt) {
  // A table at z = 0.002 seen by the cloud (50 points, 0.5 mm of noise), an object's points 2-10 cm
  // above it; the prior (the peripheral view's table) is 4 mm too low.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.0005);
  std::uniform_real_distribution<double> across(-0.1, 0.1), height(0.02, 0.1);
  FeatureCloud cloud;
  for (int i = 0; i < 50; ++i) cloud.world.emplace_back(1 + across(rng), across(rng), 0.002 + noise(rng));
  for (int i = 0; i < 30; ++i) cloud.world.emplace_back(1 + across(rng), across(rng), height(rng));
  PlaneModel prior;
  prior.offset = -0.002;
  const std::optional<PlaneModel> table = PlaneInCloud(cloud, prior, 0.012, 25);
  ASSERT_TRUE(table.has_value());
  EXPECT_NEAR(table->offset, 0.002, 0.0005);
  EXPECT_EQ(table->normal, prior.normal);
  EXPECT_FALSE(PlaneInCloud(cloud, prior, 0.012, 51).has_value()) << "too few points near the prior";
  // A report that confirmed two table points and one of the object, and has one of each as candidates.
  ValidationReport report;
  report.confirmed = {{0, 0}, {1, 55}, {2, 1}};
  report.candidates = {{3, 60}, {4, 2}};
  DropOnPlane(cloud, *table, 0.002, report);
  ASSERT_EQ(report.confirmed.size(), 1u);
  EXPECT_EQ(report.confirmed[0].after, 55);
  ASSERT_EQ(report.candidates.size(), 1u);
  EXPECT_EQ(report.candidates[0].after, 60);
}

TEST(FeatureMatching, RatioTestAndMutualCheckRefuseAmbiguousMatches) {
  std::mt19937 rng(5);
  cv::Mat before(3, 128, CV_32F), after(4, 128, CV_32F);
  for (int i = 0; i < 3; ++i) RandomDescriptor(rng).copyTo(before.row(i));
  before.row(0).copyTo(after.row(0));
  before.row(1).copyTo(after.row(1));
  before.row(1).copyTo(after.row(2));  // two equally good answers for row 1
  RandomDescriptor(rng).copyTo(after.row(3));
  const auto m = MatchFeatures(before, after, {}, {});
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].before, 0);
  EXPECT_EQ(m[0].after, 0);
  EXPECT_THROW(MatchFeatures(before, after.colRange(0, 64).clone(), {}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace saccade
