// What changed between two views in the same posture (engine/hypotheses/change.h): the region an
// object left and went to, found among camera noise, and where it stands on the table; and the
// part of a plain object's segment that moved (engine/hypotheses/moved_segment.h).
#include "engine/hypotheses/change.h"
#include "engine/hypotheses/moved_segment.h"
#include "engine/hypotheses/parallax.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

namespace saccade {
namespace {

// A camera of `width` x `height` pixels, focal length `f`, centred, without distortion.
CameraIntrinsics Intrinsics(int width, int height, double f) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = f;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

cv::Mat Noise(cv::Size size, unsigned seed, int low, int high) {
  cv::RNG rng(seed);
  cv::Mat small(size.height / 8, size.width / 8, CV_8UC3);
  rng.fill(small, cv::RNG::UNIFORM, low, high);
  cv::Mat out;
  cv::resize(small, out, size, 0, 0, cv::INTER_CUBIC);
  return out;
}

/// `background` with `object` pasted at (x, y), plus camera noise of one grey level.
cv::Mat View(const cv::Mat& background, const cv::Mat& object, int x, int y, unsigned noise_seed) {
  cv::Mat img = background.clone();
  object.copyTo(img(cv::Rect(x, y, object.cols, object.rows)));
  cv::Mat noise(img.size(), CV_16SC3);
  cv::RNG(noise_seed).fill(noise, cv::RNG::NORMAL, 0, 1);
  cv::Mat out;
  img.convertTo(out, CV_16SC3);
  out += noise;
  out.convertTo(out, CV_8UC3);
  return out;
}

TEST(Change, FindsTheRegionATexturedObjectLeftAndWentTo) {
  const cv::Size size(640, 480);
  const cv::Mat background = Noise(size, 1, 60, 200);
  const cv::Mat object = Noise({64, 80}, 2, 0, 255);
  const cv::Mat before = View(background, object, 300, 200, 3);
  cv::Mat after = View(background, object, 330, 210, 4);
  // A few single pixels that flicker: no object.
  cv::RNG rng(5);
  for (int k = 0; k < 30; ++k) {
    const int col = rng.uniform(0, 200), row = rng.uniform(0, 480);  // in turn (argument order is unspecified)
    after.at<cv::Vec3b>(row, col) = {255, 255, 255};
  }
  const ChangedRegion r = LargestChange(before, after, {});
  ASSERT_TRUE(r.found);
  // The union of the places before and after: x 300..393, y 200..289.
  EXPECT_NEAR(r.box.x, 300, 2);
  EXPECT_NEAR(r.box.y, 200, 2);
  EXPECT_NEAR(r.box.x + r.box.width, 394, 2);
  EXPECT_NEAR(r.box.y + r.box.height, 290, 2);
  EXPECT_NEAR(r.foot.y, 289, 2);
  // The bottom row is the object's after the move (x 330..393); where its smooth texture happens
  // to look like the background's it did not change.
  EXPECT_GE(r.foot.x, 330);
  EXPECT_LE(r.foot.x, 394);
  // Most of the union of both places (7,860 pixels) changed.
  EXPECT_GT(r.area, 0.6 * 7860);
  EXPECT_EQ(r.mask.size(), size);
  EXPECT_EQ(cv::countNonZero(r.mask), r.area);
}

TEST(Change, AnObjectMovedFurtherThanItsSizeLeavesTwoRegionsLargestFirst) {
  const cv::Size size(640, 480);
  const cv::Mat background = Noise(size, 1, 60, 200);
  // Dark and bright objects: every pixel of theirs differs from the background's (60..200).
  const cv::Mat small(50, 40, CV_8UC3, cv::Scalar(20, 20, 20)), large(90, 70, CV_8UC3, cv::Scalar(250, 250, 250));
  // The small object left (100, 100); the large one, moved the other way, is not in the first view.
  cv::Mat before = View(background, small, 100, 100, 3);
  cv::Mat after = View(background, large, 400, 250, 4);
  const std::vector<ChangedRegion> regions = ChangedRegions(before, after, {});
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_TRUE(regions[0].found && regions[1].found);
  EXPECT_GT(regions[0].area, regions[1].area);
  EXPECT_NEAR(regions[0].box.x, 400, 2);
  EXPECT_NEAR(regions[0].box.y, 250, 2);
  EXPECT_NEAR(regions[1].box.x, 100, 2);
  EXPECT_NEAR(regions[1].box.y, 100, 2);
  EXPECT_EQ(regions[0].changed_pixels, regions[1].changed_pixels);
  EXPECT_EQ(cv::countNonZero(regions[0].mask & regions[1].mask), 0);
  EXPECT_EQ(LargestChange(before, after, {}).box, regions[0].box);
  // Nothing changed: one region, not found.
  const std::vector<ChangedRegion> none = ChangedRegions(before, View(background, small, 100, 100, 9), {});
  ASSERT_EQ(none.size(), 1u);
  EXPECT_FALSE(none[0].found);
}

TEST(Change, APlainObjectGivesTheCrescentsBesideIt) {
  // The part of a plain object that overlaps its old place looks the same before and after; what
  // changed is beside it, and the largest changed region is one of those parts.
  const cv::Size size(640, 480);
  const cv::Mat background = Noise(size, 11, 60, 200);
  const cv::Mat object(80, 60, CV_8UC3, cv::Scalar(30, 30, 200));
  const ChangedRegion r =
      LargestChange(View(background, object, 300, 200, 12), View(background, object, 325, 200, 13), {});
  ASSERT_TRUE(r.found);
  EXPECT_GE(r.box.x, 298);
  EXPECT_LE(r.box.x + r.box.width, 387);
  EXPECT_NEAR(r.box.width, 25, 3);
  EXPECT_NEAR(r.box.height, 80, 3);
}

TEST(Change, CameraNoiseAloneIsNoChange) {
  const cv::Size size(640, 480);
  const cv::Mat background = Noise(size, 21, 0, 255);
  const cv::Mat nothing(1, 1, CV_8UC3, cv::Scalar(0, 0, 0));
  const ChangedRegion r = LargestChange(View(background, nothing, 0, 0, 22), View(background, nothing, 0, 0, 23), {});
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.changed_pixels, 0);
  // A change smaller than the smallest region is none either.
  cv::Mat after = background.clone();
  after(cv::Rect(100, 100, 5, 5)).setTo(cv::Scalar(255, 0, 255));
  EXPECT_FALSE(LargestChange(background, after, {}).found);
}

TEST(Change, RefusesImagesThatCannotBeCompared) {
  const cv::Mat a(480, 640, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(LargestChange(a, cv::Mat(), {}), std::invalid_argument);
  EXPECT_THROW(LargestChange(a, cv::Mat(240, 320, CV_8UC3), {}), std::invalid_argument);
  EXPECT_THROW(LargestChange(a, cv::Mat(480, 640, CV_8UC1), {}), std::invalid_argument);
  EXPECT_THROW(LargestChange(cv::Mat(480, 640, CV_32FC1), cv::Mat(480, 640, CV_32FC1), {}), std::invalid_argument);
  ChangeOptions bad;
  bad.threshold = 0;
  EXPECT_THROW(LargestChange(a, a, bad), std::invalid_argument);
}

TEST(Change, TheArrivedPartIsWhereTheTableWasAndIsNoLonger) {
  // An object moved from (100, 100) to (400, 250), the larger of its two places the one it left
  // (it showed more of itself there): the part that arrived is where the table was before and is
  // not after, whichever of the two changed regions is the larger.
  const cv::Size size(640, 480);
  const cv::Rect left_from(100, 100, 90, 70), went_to(400, 250, 50, 40);
  cv::Mat changed(size, CV_8U, cv::Scalar(0));
  changed(left_from).setTo(255);
  changed(went_to).setTo(255);
  cv::Mat table_before(size, CV_8U, cv::Scalar(255)), table_after = table_before.clone();
  table_before(left_from).setTo(0);  // the object stood there
  table_after(went_to).setTo(0);     // and stands here
  ASSERT_EQ(LargestChange(changed, cv::Mat(size, CV_8U, cv::Scalar(0)), {}).box, left_from);
  const ChangedRegion arrived = ArrivedPart(changed, table_before, table_after, {});
  ASSERT_TRUE(arrived.found);
  EXPECT_EQ(arrived.box, went_to);
  EXPECT_EQ(arrived.area, went_to.area());
  EXPECT_NEAR(arrived.foot.y, went_to.y + went_to.height - 1, 1e-3);
  EXPECT_EQ(arrived.changed_pixels, left_from.area() + went_to.area());
  // What the object hid when it stood there (another object, not the table) did not arrive.
  cv::Mat hidden_after = table_after.clone();
  hidden_after(left_from).setTo(0);
  EXPECT_EQ(ArrivedPart(changed, table_before, hidden_after, {}).box, went_to);
  // Without a textured table (no pixel is known to be the table) nothing is known to have arrived.
  const cv::Mat unknown(size, CV_8U, cv::Scalar(0));
  EXPECT_FALSE(ArrivedPart(changed, unknown, unknown, {}).found);
  EXPECT_THROW(ArrivedPart(changed, cv::Mat(240, 320, CV_8U), table_after, {}), std::invalid_argument);
  EXPECT_THROW(ArrivedPart(cv::Mat(size, CV_32F), table_before, table_after, {}), std::invalid_argument);
}

TEST(Change, AroundTheArrivedPartAreTheRegionsItOverlapsNotThePlaceTheObjectLeft) {
  // An object moved 5 cm, overlapping where it stood: one changed region (its old and new outline
  // together), of which the arrived part is the strip that was the table. A second object's
  // change elsewhere is not around it.
  const cv::Size size(640, 480);
  const cv::Rect overlapping(100, 100, 120, 60), arrived_strip(180, 100, 40, 60), elsewhere(400, 300, 50, 50);
  ChangedRegion part;
  part.found = true;
  part.mask = cv::Mat(size, CV_8U, cv::Scalar(0));
  part.mask(arrived_strip).setTo(255);
  cv::Mat changed(size, CV_8U, cv::Scalar(0));
  changed(overlapping).setTo(255);
  changed(elsewhere).setTo(255);
  const std::vector<ChangedRegion> regions = RegionsOfChange(changed, {});
  ASSERT_EQ(regions.size(), 2u);
  const cv::Mat around = ChangeAround(part, regions);
  EXPECT_EQ(cv::countNonZero(around), overlapping.area());
  EXPECT_EQ(cv::countNonZero(around(overlapping)), overlapping.area());
  EXPECT_EQ(cv::countNonZero(around(elsewhere)), 0);
  // A part that touches no region is only itself.
  ChangedRegion apart = part;
  apart.mask = cv::Mat(size, CV_8U, cv::Scalar(0));
  apart.mask(cv::Rect(10, 400, 20, 20)).setTo(255);
  EXPECT_EQ(cv::countNonZero(ChangeAround(apart, regions)), 400);
  EXPECT_THROW(ChangeAround(ChangedRegion{}, regions), std::invalid_argument);
  std::vector<ChangedRegion> smaller = regions;
  smaller[0].mask = cv::Mat(240, 320, CV_8U, cv::Scalar(0));
  EXPECT_THROW(ChangeAround(part, smaller), std::invalid_argument);
}

TEST(Change, PlacesTheRegionOnTheTable) {
  // A camera 0.5 m above the table, looking forward and 10 degrees down.
  StereoGeometry g;
  g.left = PinholeCamera(Intrinsics(640, 480, 500));
  const double a = 10 * M_PI / 180;
  const Eigen::Vector3d z(std::cos(a), 0, -std::sin(a)), x(0, -1, 0);
  Eigen::Matrix3d r;
  r << x, z.cross(x), z;
  g.world_from_left.linear() = r;
  g.world_from_left.translation() = Eigen::Vector3d(0, 0, 0.5);
  auto pixel = [&](const Eigen::Vector3d& world) {
    const auto p = g.left.Project(g.world_from_left.inverse() * world);
    EXPECT_TRUE(p.has_value());
    return cv::Point2f(static_cast<float>(p->x()), static_cast<float>(p->y()));
  };
  PlaneModel table;  // z = 0
  const Eigen::Vector3d foot(1.0, 0.1, 0), centre(1.0, 0.1, 0.06);
  ChangedRegion region;
  region.found = true;
  region.foot = pixel(foot);
  region.centroid = pixel(centre);
  const auto at = RegionOnTable(region, g, table);
  ASSERT_TRUE(at.has_value());
  EXPECT_LT((*at - centre).norm(), 1e-3) << at->transpose();
  // A region whose lowest point lies above the horizon does not stand on the table.
  region.foot = region.centroid = {320, 0};
  EXPECT_FALSE(RegionOnTable(region, g, table).has_value());
  region.found = false;
  EXPECT_FALSE(RegionOnTable(region, g, table).has_value());
}

TEST(SegmentAbovePlane, RejectsImagesThatDoNotFitTheCamerasAndBadOptions) {
  StereoGeometry g;
  g.left = g.right = PinholeCamera(Intrinsics(64, 48, 80));
  const cv::Mat image(48, 64, CV_8UC3, cv::Scalar(90, 90, 90));
  const PlaneModel table;
  const Eigen::Vector3d at(0, 0, 1);
  EXPECT_THROW(SegmentAbovePlane(cv::Mat(), image, g, table, at, {}), std::invalid_argument);
  EXPECT_THROW(SegmentAbovePlane(image, cv::Mat(40, 64, CV_8UC3), g, table, at, {}), std::invalid_argument);
  EXPECT_THROW(SegmentAbovePlane(image, cv::Mat(48, 64, CV_16UC1), g, table, at, {}), std::invalid_argument);
  ParallaxOptions bad;
  bad.min_height = bad.table_tolerance;
  EXPECT_THROW(SegmentAbovePlane(image, image, g, table, at, bad), std::invalid_argument);
  // A uniform pair has no parallax anywhere: nothing is found, and the reason says so.
  const ParallaxSegment none = SegmentAbovePlane(image, image, g, table, at, {});
  EXPECT_FALSE(none.found);
  EXPECT_FALSE(none.reason.empty());
}

TEST(SegmentCentre, IsWhereTheSegmentCentresRayMeetsTheUprightPlaneThroughTheFixation) {
  // The left camera 1 m from the fixation, looking along +y (world z up), 0.3 m above the table.
  StereoGeometry g;
  g.left = g.right = PinholeCamera(Intrinsics(640, 480, 800));
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d::UnitX();   // image x: world x
  r.col(1) = -Eigen::Vector3d::UnitZ();  // image y: down
  r.col(2) = Eigen::Vector3d::UnitY();   // optical axis: forward
  g.world_from_left.linear() = r;
  g.world_from_left.translation() = Eigen::Vector3d(0, 0, 0.3);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ(), fixation(0, 1, 0.3);
  // The principal point's ray meets the plane at the fixation itself.
  const auto centre = OnUprightPlane(g, up, fixation, {319.5, 239.5});
  ASSERT_TRUE(centre.has_value());
  EXPECT_LT((*centre - fixation).norm(), 1e-9);
  // 80 px right of it, 1 m away at f = 800: 10 cm to the right, on the plane y = 1.
  const auto right = OnUprightPlane(g, up, fixation, {399.5, 239.5});
  ASSERT_TRUE(right.has_value());
  EXPECT_NEAR(right->x(), 0.10, 1e-9);
  EXPECT_NEAR(right->y(), 1.0, 1e-9);
  EXPECT_NEAR(right->z(), 0.3, 1e-9);
  // The plane behind the camera, and a camera straight above the point: nothing.
  EXPECT_FALSE(OnUprightPlane(g, up, Eigen::Vector3d(0, -1, 0.3), {399.5, 239.5}).has_value());
  EXPECT_FALSE(OnUprightPlane(g, up, Eigen::Vector3d(0, 0, 0), {319.5, 239.5}).has_value());
  // A segment: a 40 x 40 square whose centre is 80 px right of and 40 px below the principal point.
  ParallaxSegment segment;
  segment.mask = cv::Mat::zeros(480, 640, CV_8U);
  segment.mask(cv::Rect(380, 260, 40, 40)).setTo(255);
  EXPECT_FALSE(SegmentCentre(segment, g, up, fixation).has_value()) << "a segment not found has no centre";
  segment.found = true;
  const auto c = SegmentCentre(segment, g, up, fixation);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->x(), 0.10, 1e-9);
  EXPECT_NEAR(c->y(), 1.0, 1e-9);
  EXPECT_NEAR(c->z(), 0.25, 1e-9);
}

// A plain green object beside a blue one that stands still, both in one segment (as plane plus
// parallax joins objects that touch in the image): the object moves 30 px, less than its 90 px
// width, so the middle of it looks the same before and after.
struct JoinedSegment {
  cv::Mat background = Noise({640, 480}, 31, 60, 200);
  cv::Mat object_mask = cv::Mat::zeros(480, 640, CV_8U), neighbour_mask = cv::Mat::zeros(480, 640, CV_8U);
  cv::Mat before, after_move, after_nothing;
  JoinedSegment() {
    cv::ellipse(object_mask, {300, 240}, {45, 35}, 0, 0, 360, 255, cv::FILLED);
    neighbour_mask(cv::Rect(344, 190, 40, 100)).setTo(255);
    neighbour_mask &= ~object_mask;
    before = Paint(0);
    after_move = Paint(-30);
    after_nothing = Paint(0, 43);
  }
  cv::Mat Segment() const { return object_mask | neighbour_mask; }
  cv::Mat Paint(int shift, unsigned noise = 42) const {
    cv::Mat img = background.clone();
    img.setTo(cv::Scalar(200, 60, 30), neighbour_mask);
    cv::Mat moved;
    const cv::Mat shift_right = (cv::Mat_<double>(2, 3) << 1, 0, shift, 0, 1, 0);
    cv::warpAffine(object_mask, moved, shift_right, object_mask.size(), cv::INTER_NEAREST);
    img.setTo(cv::Scalar(40, 170, 60), moved);
    return View(img, cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(0)), 0, 0, noise);
  }
};

TEST(MovedSegment, ThePartThatMovedIsTheObjectWithoutTheNeighbourTheSegmentJoined) {
  const JoinedSegment scene;
  const MovedSegment part = MovedPartOfSegment(scene.Segment(), scene.before, scene.after_move, {});
  ASSERT_TRUE(part.found) << part.reason;
  const double object = cv::countNonZero(scene.object_mask);
  const double on = cv::countNonZero(part.mask & scene.object_mask);
  EXPECT_EQ(part.area, cv::countNonZero(part.mask));
  EXPECT_GE(on / part.area, 0.98) << "precision";
  EXPECT_GE(on / object, 0.95) << "recall: the unchanged middle joins by its colour";
  EXPECT_LE(cv::countNonZero(part.mask & scene.neighbour_mask), 0.01 * cv::countNonZero(scene.neighbour_mask));
  // The changed pixels alone miss the middle of the object.
  MovedSegmentOptions changed_only;
  changed_only.complete = false;
  const MovedSegment crescent = MovedPartOfSegment(scene.Segment(), scene.before, scene.after_move, changed_only);
  ASSERT_TRUE(crescent.found);
  EXPECT_LT(cv::countNonZero(crescent.mask & scene.object_mask) / object, 0.8);
  EXPECT_NEAR(part.moved, crescent.moved, 1e-12);
  EXPECT_NEAR(part.moved, cv::countNonZero(crescent.mask) / static_cast<double>(cv::countNonZero(scene.Segment())),
              1e-9);
}

TEST(MovedSegment, ThePartIsTheSameWhateverRanBefore) {
  // GrabCut seeds its colour models from the thread's random generator; a replay must give the
  // same views, so the part may not depend on what drew from it before.
  const JoinedSegment scene;
  const cv::Mat first = MovedPartOfSegment(scene.Segment(), scene.before, scene.after_move, {}).mask;
  for (int i = 0; i < 1000; ++i) cv::theRNG().next();
  const cv::Mat second = MovedPartOfSegment(scene.Segment(), scene.before, scene.after_move, {}).mask;
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(cv::countNonZero(first != second), 0);
}

TEST(MovedSegment, ASegmentThatDidNotMoveHasNoMovedPart) {
  const JoinedSegment scene;
  const MovedSegment part = MovedPartOfSegment(scene.Segment(), scene.before, scene.after_nothing, {});
  EXPECT_FALSE(part.found);
  EXPECT_LT(part.moved, 0.01);
  EXPECT_NE(part.reason.find("changed with the move"), std::string::npos) << part.reason;
  // The neighbour alone as the segment: the object's move changes a sliver of it at most.
  EXPECT_FALSE(MovedPartOfSegment(scene.neighbour_mask, scene.before, scene.after_move, {}).found);
}

TEST(MovedSegment, RefusesMasksThatDoNotFitTheImages) {
  const JoinedSegment scene;
  EXPECT_THROW(MovedPartOfSegment(cv::Mat(), scene.before, scene.after_move, {}), std::invalid_argument);
  EXPECT_THROW(MovedPartOfSegment(cv::Mat::zeros(240, 320, CV_8U), scene.before, scene.after_move, {}),
               std::invalid_argument);
  EXPECT_THROW(MovedPartOfSegment(scene.Segment(), scene.before, cv::Mat(), {}), std::invalid_argument);
  MovedSegmentOptions bad;
  bad.min_moved = 2;
  EXPECT_THROW(MovedPartOfSegment(scene.Segment(), scene.before, scene.after_move, bad), std::invalid_argument);
}

}  // namespace
}  // namespace saccade
