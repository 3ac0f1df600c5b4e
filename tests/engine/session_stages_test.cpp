// The session's stages alone, on synthetic clouds: the motion search tries its strategies in
// the order configured and says why each failed, and what is recognised after a step is chosen
// by one rule with one typed reason.
#include <gtest/gtest.h>

#include <random>

#include "engine/geometry/head_model.h"
#include "engine/geometry/stereo.h"
#include "engine/session/motion.h"
#include "engine/session/point_sets.h"
#include "engine/session/subject.h"

namespace saccade {
namespace {

/// 40 points of an object in a 10 cm box at 1 m (before), and the same features after the object
/// moved by `motion` (descriptors with a little noise).
struct MovedObject {
  FeatureCloud before, after;
  std::vector<int> all;
  Isometry3d motion = Isometry3d::Identity();
};

MovedObject MakeMovedObject(const Isometry3d& motion, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(-0.05, 0.05);
  std::uniform_real_distribution<float> value(0, 60);
  std::normal_distribution<float> noise(0, 1);
  MovedObject o;
  o.motion = motion;
  const int n = 40;
  o.before.descriptors.create(n, 128, CV_32F);
  o.after.descriptors.create(n, 128, CV_32F);
  for (int i = 0; i < n; ++i) {
    const double z = box(rng), y = box(rng), x = box(rng);  // drawn in turn: the order is the compiler's otherwise
    const Eigen::Vector3d p = Eigen::Vector3d(1.0, 0.0, 0.1) + Eigen::Vector3d(x, y, z);
    for (int k = 0; k < 128; ++k) {
      const float d = value(rng);
      o.before.descriptors.at<float>(i, k) = d;
      o.after.descriptors.at<float>(i, k) = d + noise(rng);
    }
    o.before.world.push_back(p);
    o.before.in_camera.push_back(p);
    o.before.image.emplace_back(0.f, 0.f);
    o.after.world.push_back(motion * p);
    o.after.in_camera.push_back(motion * p);
    o.after.image.emplace_back(0.f, 0.f);
    o.all.push_back(i);
  }
  return o;
}

CameraFrames BlankFrames() {
  CameraFrames f;
  for (auto& image : f.images) image = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  return f;
}

/// The evidence of a move whose foveal view shows `object` and whose peripheral view shows nothing.
struct Move {
  MovedObject object = MakeMovedObject(Isometry3d(Eigen::Translation3d(0.05, 0.02, 0)), 7);
  FeatureCloud empty;
  std::vector<int> none;
  CameraFrames before = BlankFrames(), after = BlankFrames();
  Head head = LoadHead(DefaultHeadDirectory());
  std::vector<StageTime> timings;
  int foveal_clouds = 0, peripheral_clouds = 0;
  ValidationOptions validation;
  MotionFindingOptions options;

  Move() {
    options.validation = &validation;
    options.peripheral = &validation;
    options.change = &change;
  }
  MoveEvidence Evidence() {
    return MoveEvidence(
        before, after, object.before, object.all, empty, none, Eigen::Vector3d(1.0, 0.0, 0.1),
        HeadStereo(head, after.joints, false),
        [this](bool foveal, const char*) {
          ++(foveal ? foveal_clouds : peripheral_clouds);
          return foveal ? object.after : empty;
        },
        timings);
  }
  ChangeOptions change;
};

TEST(MotionSearch, TheFovealTrackingFindsTheObjectsMotionWithoutThePeripheralCloud) {
  Move m;
  MoveEvidence e = m.Evidence();
  const MotionFinding found = FindMotion(DefaultMotionStrategies(), e, m.options);
  ASSERT_EQ(found.estimate.source, MotionSource::kFoveal) << found.why_not;
  EXPECT_FALSE(found.estimate.where_only);
  EXPECT_LT((found.estimate.motion.translation() - m.object.motion.translation()).norm(), 1e-3);
  EXPECT_GE(found.estimate.support, 30);
  EXPECT_EQ(m.foveal_clouds, 1);
  EXPECT_EQ(m.peripheral_clouds, 0);  // the search stopped at the first strategy
  EXPECT_TRUE(found.why_not.empty());
}

TEST(MotionSearch, TriesTheStrategiesInTheOrderGivenAndSaysWhyEachBeforeTheWinnerFailed) {
  Move m;
  MoveEvidence e = m.Evidence();
  const MotionFinding found = FindMotion({MotionSource::kPeripheral, MotionSource::kFoveal}, e, m.options);
  EXPECT_EQ(found.estimate.source, MotionSource::kFoveal);
  EXPECT_EQ(m.peripheral_clouds, 1);
  EXPECT_EQ(found.why_not.rfind("peripheral: ", 0), 0u) << found.why_not;
}

TEST(MotionSearch, NothingChangedInTheImageIsNoMotion) {
  Move m;
  MoveEvidence e = m.Evidence();
  const MotionFinding found = FindMotion({MotionSource::kChange}, e, m.options);
  EXPECT_FALSE(found.estimate.Found());
  EXPECT_EQ(found.why_not, "nothing changed in the image (0 changed pixels)");
  EXPECT_EQ(m.foveal_clouds + m.peripheral_clouds, 0);
}

TEST(MotionSearch, SourcesHaveOneNameEach) {
  for (MotionSource s : {MotionSource::kNone, MotionSource::kFoveal, MotionSource::kPeripheral, MotionSource::kChange,
                         MotionSource::kWeakTracking})
    EXPECT_EQ(MotionSourceFromName(MotionSourceName(s)), s);
  EXPECT_FALSE(MotionSourceFromName("guess"));
  EXPECT_THROW(MakeMotionStrategy(MotionSource::kNone), std::invalid_argument);
  EXPECT_EQ(Without(DefaultMotionStrategies(), MotionSource::kChange),
            (std::vector<MotionSource>{MotionSource::kFoveal, MotionSource::kPeripheral, MotionSource::kWeakTracking}));
}

TEST(WhereItStands, ThePointsNearTheVerticalThroughThePlaceWhateverTheirHeight) {
  // The world's vertical is z. Points 4 cm and 40 cm from the vertical through (1, 0, 0), at
  // heights from the table to 30 cm; the median of the near ones is on that vertical.
  FeatureCloud cloud;
  cloud.world = {{1.04, 0, 0.0}, {1.0, 0.04, 0.3}, {0.97, -0.02, 0.1}, {1.4, 0, 0.05}, {1.0, -0.4, 0.05}};
  const std::vector<int> all = {0, 1, 2, 3, 4};
  const Eigen::Vector3d at(1, 0, 0.05);
  EXPECT_EQ(PointsNearVertical(cloud, all, at, Eigen::Vector3d(0, 0, 2), 0.10), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(PointsNearVertical(cloud, {3, 1}, at, Eigen::Vector3d::UnitZ(), 0.10), (std::vector<int>{1}));
  EXPECT_TRUE(PointsNearVertical(cloud, all, at, Eigen::Vector3d::UnitZ(), 0.01).empty());
  const std::optional<Eigen::Vector3d> median = MedianPoint(cloud, {0, 1, 2});
  ASSERT_TRUE(median.has_value());
  EXPECT_NEAR(median->x(), 1.0, 1e-12);
  EXPECT_NEAR(median->y(), 0.0, 1e-12);
  EXPECT_NEAR(median->z(), 0.1, 1e-12);
  EXPECT_FALSE(MedianPoint(cloud, {}).has_value());
}

/// A view with `n` descriptor rows.
LearnedView ViewOf(int n) {
  LearnedView v;
  v.descriptors = cv::Mat::zeros(n, 128, CV_32F);
  return v;
}

std::vector<int> Points(int n) {
  std::vector<int> p(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) p[static_cast<size_t>(i)] = i;
  return p;
}

TEST(WhatIsRecognised, WhereTheHeadLooksIsItsPointsElseThePlainSegmentElseFewPoints) {
  const SubjectOptions o;  // 10 points are a textured view, 3 the least
  const std::optional<LearnedView> segment = ViewOf(20), none;
  int segments_made = 0;
  const SegmentSource with = [&]() -> const std::optional<LearnedView>& {
    ++segments_made;
    return segment;
  };
  const SegmentSource without = [&]() -> const std::optional<LearnedView>& { return none; };
  EXPECT_EQ(WhereTheHeadLooks(Points(12), with, o).from, RecognisedFrom::kFixation);
  EXPECT_EQ(segments_made, 0);  // a textured view needs no segment
  const RecognitionSubject plain = WhereTheHeadLooks(Points(5), with, o);
  EXPECT_EQ(plain.from, RecognisedFrom::kSegment);
  EXPECT_EQ(plain.view, &*segment);
  EXPECT_EQ(WhereTheHeadLooks(Points(5), without, o).from, RecognisedFrom::kFixation);
  EXPECT_EQ(WhereTheHeadLooks(Points(2), without, o).from, RecognisedFrom::kNothing);
}

TEST(WhatIsRecognised, AfterAMoveTheConfirmedFeaturesUnlessTooFew) {
  const SubjectOptions o;
  const std::optional<LearnedView> none;
  const SegmentSource no_segment = [&]() -> const std::optional<LearnedView>& { return none; };
  int looked = 0;
  auto fixation = [&](int n) {
    return [&looked, n] {
      ++looked;
      return Points(n);
    };
  };
  const LearnedView many = ViewOf(30), few = ViewOf(4);
  const RecognitionSubject confirmed = ChooseSubjectAfterMove(true, &many, fixation(12), no_segment, o);
  EXPECT_EQ(confirmed.from, RecognisedFrom::kConfirmed);
  EXPECT_EQ(confirmed.view, &many);
  EXPECT_EQ(looked, 0);
  EXPECT_EQ(ChooseSubjectAfterMove(true, &few, fixation(12), no_segment, o).from, RecognisedFrom::kFixation);
  EXPECT_EQ(ChooseSubjectAfterMove(true, &few, fixation(0), no_segment, o).from, RecognisedFrom::kConfirmed);
  EXPECT_EQ(ChooseSubjectAfterMove(false, nullptr, fixation(0), no_segment, o).from, RecognisedFrom::kNothing);
  SubjectOptions paper = o;
  paper.recognise_unconfirmed = false;
  EXPECT_EQ(ChooseSubjectAfterMove(false, nullptr, fixation(12), no_segment, paper).from, RecognisedFrom::kNothing);
  EXPECT_EQ(ChooseSubjectAfterMove(true, &few, fixation(12), no_segment, paper).from, RecognisedFrom::kConfirmed);
  // The peripheral view's tracked features answer however few they are, but not when none is left.
  const RecognitionSubject tracked = OfTracked(few);
  EXPECT_EQ(tracked.from, RecognisedFrom::kConfirmed);
  EXPECT_EQ(tracked.view, &few);
  EXPECT_EQ(OfTracked(ViewOf(0)).from, RecognisedFrom::kNothing);
  EXPECT_EQ(OfTracked(ViewOf(0)).view, nullptr);
  EXPECT_TRUE(IsUnconfirmed(RecognisedFrom::kSegment));
  EXPECT_FALSE(IsUnconfirmed(RecognisedFrom::kConfirmed));
  EXPECT_STREQ(RecognisedFromName(RecognisedFrom::kWholeView), "whole view");
  // A plain object's moved segments are what its moves confirmed, as accumulated features are.
  EXPECT_FALSE(IsUnconfirmed(RecognisedFrom::kMovedSegments));
  EXPECT_STREQ(RecognisedFromName(RecognisedFrom::kMovedSegments), "moved segments");
}

}  // namespace
}  // namespace saccade
