// A person's hand on the simulated table (devices/sim/hand.h): slides that stop at the contact
// with another object and at the table's edge, places for new objects, names, and the moves the
// simulated teacher would not make.
#include "devices/sim/hand.h"

#include <gtest/gtest.h>

#include <cmath>

namespace saccade::sim {
namespace {

/// Two built-in objects on the default 0.9 x 1.4 m table: a tea box (7 x 14 cm) at (0.80, 0.20)
/// and a soup can (6.8 cm across) at (0.80, -0.05).
LoadedScene TwoObjects() {
  Scene scene;
  scene.source = "two objects (test)";
  scene.objects = {{"tea", "builtin:tea_box", 0.80, 0.20, 0.0}, {"soup", "builtin:soup_can", 0.80, -0.05, 0.0}};
  return LoadScene(scene);
}

SceneObject Target(const LoadedScene& s, size_t i, double x, double y, double yaw) {
  SceneObject o = s.scene.objects[i];
  o.x = x, o.y = y, o.yaw = yaw;
  return o;
}

TEST(HandSlide, GoesWhereTheHandTakesItWhenThePathIsFree) {
  const LoadedScene scene = TwoObjects();
  const SlideResult r = SlideObject(scene, 0, Target(scene, 0, 0.95, 0.30, 0.4));
  EXPECT_EQ(r.touched, -1);
  EXPECT_FALSE(r.at_edge);
  EXPECT_NEAR(r.pose.x, 0.95, 1e-12);
  EXPECT_NEAR(r.pose.y, 0.30, 1e-12);
  EXPECT_NEAR(r.pose.yaw, 0.4, 1e-12);
  EXPECT_EQ(r.pose.name, "tea");
}

TEST(HandSlide, StopsAtTheContactWithAnotherObjectOnTheWay) {
  const LoadedScene scene = TwoObjects();
  const HandOptions options;
  // Through the can and 10 cm beyond it.
  const SlideResult r = SlideObject(scene, 0, Target(scene, 0, 0.80, -0.15, 0.0), options);
  EXPECT_EQ(r.touched, 1);
  EXPECT_NEAR(r.pose.x, 0.80, 1e-12) << "it stays on the straight path";
  EXPECT_LT(r.pose.y, 0.20);
  EXPECT_GT(r.pose.y, -0.05);
  LoadedScene after = scene;
  after.scene.objects[0] = r.pose;
  const double gap = ConvexDistance(after.WorldFootprint(0), after.WorldFootprint(1));
  EXPECT_FALSE(ConvexOverlap(after.WorldFootprint(0), after.WorldFootprint(1)));
  EXPECT_GE(gap, options.contact_gap - 1e-9);
  EXPECT_LE(gap, options.contact_gap + 0.0005) << "it stops at the contact, not short of it";
  // From there, on towards the can: it does not move.
  const SlideResult again = SlideObject(after, 0, Target(after, 0, 0.80, -0.15, 0.0), options);
  EXPECT_EQ(again.touched, 1);
  EXPECT_NEAR(again.pose.y, r.pose.y, 1e-6);
  // Away from it: it goes.
  const SlideResult away = SlideObject(after, 0, Target(after, 0, 0.80, 0.25, 0.0), options);
  EXPECT_EQ(away.touched, -1);
  EXPECT_NEAR(away.pose.y, 0.25, 1e-12);
}

TEST(HandSlide, TurningIntoAnotherObjectStopsTheTurnAtTheContact) {
  LoadedScene scene = TwoObjects();
  // The can a centimetre from the middle of the box's long side: a quarter turn brings the box's
  // long half against it.
  double half_x = 0, half_y = 0;
  for (const Eigen::Vector2d& p : scene.footprints[0])
    half_x = std::max(half_x, std::abs(p.x())), half_y = std::max(half_y, std::abs(p.y()));
  const double can_radius = 0.034, gap = 0.01;
  SceneObject& can = scene.scene.objects[1];
  const SceneObject& box = scene.scene.objects[0];
  if (half_x < half_y) {
    can.x = box.x + half_x + gap + can_radius, can.y = box.y;
  } else {
    can.x = box.x, can.y = box.y + half_y + gap + can_radius;
  }
  ASSERT_EQ(scene.GeometryProblem(), "");
  LoadedScene quarter = scene;
  quarter.scene.objects[0].yaw = M_PI / 2;
  ASSERT_TRUE(ConvexOverlap(quarter.WorldFootprint(0), quarter.WorldFootprint(1))) << "the test's premise";
  const SlideResult turned = SlideObject(scene, 0, Target(scene, 0, box.x, box.y, M_PI / 2));
  EXPECT_EQ(turned.touched, 1);
  EXPECT_GT(turned.pose.yaw, 0.05) << "it turns until the contact";
  EXPECT_LT(turned.pose.yaw, M_PI / 2);
  LoadedScene after = scene;
  after.scene.objects[0] = turned.pose;
  EXPECT_FALSE(ConvexOverlap(after.WorldFootprint(0), after.WorldFootprint(1)));
}

TEST(HandSlide, StaysOnTheTable) {
  const LoadedScene scene = TwoObjects();
  const SlideResult r = SlideObject(scene, 0, Target(scene, 0, 0.80, 1.0, 0.0));  // the table ends at y = 0.7
  EXPECT_TRUE(r.at_edge);
  EXPECT_EQ(r.touched, -1);
  LoadedScene after = scene;
  after.scene.objects[0] = r.pose;
  EXPECT_TRUE(InsideRect(after.WorldFootprint(0), after.scene.table.Min(), after.scene.table.Max()));
  EXPECT_FALSE(InsideRect(after.WorldFootprint(0), after.scene.table.Min(), after.scene.table.Max(), 0.001))
      << "it stops at the edge, not short of it";
}

TEST(HandSlide, AnObjectThatStandsTooNearAnotherCanBeMovedAway) {
  LoadedScene scene = TwoObjects();
  const SlideResult near = SlideObject(scene, 0, Target(scene, 0, 0.80, -0.15, 0.0), HandOptions{.contact_gap = 0.0});
  scene.scene.objects[0] = near.pose;  // touching, closer than the default gap
  const SlideResult away = SlideObject(scene, 0, Target(scene, 0, 0.80, 0.30, 0.0));
  EXPECT_EQ(away.touched, -1);
  EXPECT_NEAR(away.pose.y, 0.30, 1e-12);
  const SlideResult closer = SlideObject(scene, 0, Target(scene, 0, 0.80, -0.15, 0.0));
  EXPECT_EQ(closer.touched, 1);
  EXPECT_NEAR(closer.pose.y, near.pose.y, 1e-6) << "nor nearer still";
}

TEST(FreePlace, IsTheNearestPlaceWithTheClearanceAndNoneWhenTheTableIsFull) {
  const LoadedScene scene = TwoObjects();
  const HandOptions options;
  const Polygon& can = scene.footprints[1];
  // Where the can stands there is no room; the place found is free and as near as the rings go.
  const auto place = FreePlace(scene, can, {0.80, -0.05}, options);
  ASSERT_TRUE(place);
  const Polygon placed = Place(can, place->x(), place->y(), 0);
  for (size_t k = 0; k < scene.scene.objects.size(); ++k)
    EXPECT_GE(ConvexDistance(placed, scene.WorldFootprint(k)), options.place_clearance - 1e-9);
  EXPECT_LT((*place - Eigen::Vector2d(0.80, -0.05)).norm(), 0.07 + options.place_clearance + 0.01);
  // A free spot is taken as it is.
  const auto free = FreePlace(scene, can, {1.1, -0.4}, options);
  ASSERT_TRUE(free);
  EXPECT_NEAR((*free - Eigen::Vector2d(1.1, -0.4)).norm(), 0, 1e-12);
  // A table smaller than the object holds none.
  LoadedScene tiny = scene;
  tiny.scene.objects.clear();
  tiny.meshes.clear();
  tiny.footprints.clear();
  tiny.scene.table.size = {0.05, 0.05};
  EXPECT_FALSE(FreePlace(tiny, can, tiny.scene.table.center, options));
}

TEST(NewObjectName, IsTheMeshNameMadeUniqueInTheScene) {
  const LoadedScene scene = TwoObjects();
  EXPECT_EQ(NewObjectName(scene.scene, "builtin:cereal_box"), "cereal_box");
  EXPECT_EQ(NewObjectName(scene.scene, "data:ycb/011_banana"), "011_banana");
  EXPECT_EQ(NewObjectName(scene.scene, "/data/ycb/011_banana/"), "011_banana");
  Scene with = scene.scene;
  with.objects.push_back({"cereal_box", "builtin:cereal_box", 1, 0, 0});
  EXPECT_EQ(NewObjectName(with, "builtin:cereal_box"), "cereal_box_2");
  with.objects.push_back({"cereal_box_2", "builtin:cereal_box", 1, 0.3, 0});
  EXPECT_EQ(NewObjectName(with, "builtin:cereal_box"), "cereal_box_3");
  EXPECT_EQ(NewObjectName(scene.scene, "builtin:tea_box"), "tea_box");
}

TEST(MoveBeyondTheTeacher, WarnsOfMovesFartherOrMoreTurnedThanTheSimulatedTeacherMakes) {
  const TeacherOptions teacher;
  const SceneObject before{"tea", "builtin:tea_box", 0.8, 0.2, 0.1};
  SceneObject within = before;
  within.y += 0.06, within.yaw += 10 * M_PI / 180;
  EXPECT_TRUE(MoveBeyondTheTeacher(before, within, teacher).empty());
  SceneObject far = before;
  far.x += 0.15;
  const auto far_warnings = MoveBeyondTheTeacher(before, far, teacher);
  ASSERT_EQ(far_warnings.size(), 1u);
  EXPECT_NE(far_warnings[0].find("15.0 cm"), std::string::npos) << far_warnings[0];
  SceneObject turned = before;
  turned.yaw -= 2 * M_PI - 30 * M_PI / 180;  // 30 degrees, the long way round
  const auto turned_warnings = MoveBeyondTheTeacher(before, turned, teacher);
  ASSERT_EQ(turned_warnings.size(), 1u);
  EXPECT_NE(turned_warnings[0].find("turned 30 deg"), std::string::npos) << turned_warnings[0];
}

}  // namespace
}  // namespace saccade::sim
