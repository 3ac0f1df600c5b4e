#include "devices/sim/teacher.h"

#include <gtest/gtest.h>

#include "engine/util/data_dir.h"

namespace saccade::sim {
namespace {

LoadedScene DefaultScene() {
  return LoadSceneFile(AssetsDir() + "/scenes/default.json",
                       HeadModel::FromUrdfFile(DefaultHeadDirectory() + "/head.urdf"));
}

const Eigen::Vector3d kViewer(0.08, 0.0, 0.60);

TEST(SimulatedTeacher, MovesMainlyLaterallyByThreeToTenCentimetresWithSmallRotations) {
  LoadedScene scene = DefaultScene();
  const TeacherOptions options;
  int moves = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    for (const auto& object : scene.scene.objects) {
      const TeacherMove m = PlanTeacherMove(scene, object.name, seed, kViewer, options);
      ASSERT_TRUE(m.ok) << m.error;
      ++moves;
      EXPECT_GE(m.Shift(), 0.03 - 1e-12);
      EXPECT_LE(m.Shift(), 0.10 + 1e-12);
      EXPECT_LE(std::abs(std::remainder(m.Rotation(), 2 * M_PI)), 20.0 * M_PI / 180 + 1e-12);
      // Direction within 30 degrees of the lateral direction (either way).
      const Eigen::Vector2d d(m.after.x - m.before.x, m.after.y - m.before.y);
      const Eigen::Vector2d to_object = Eigen::Vector2d(m.before.x, m.before.y) - kViewer.head<2>();
      const Eigen::Vector2d lateral = Eigen::Vector2d(-to_object.y(), to_object.x()).normalized();
      const double cos_angle = std::abs(d.normalized().dot(lateral));
      EXPECT_GE(cos_angle, std::cos(30.0 * M_PI / 180) - 1e-9);
      // Never into another object nor off the table, with the clearance.
      LoadedScene after = scene;
      ApplyTeacherMove(after, m);
      EXPECT_EQ(after.GeometryProblem(), "");
      const size_t i = static_cast<size_t>(m.object);
      EXPECT_TRUE(
          InsideRect(after.WorldFootprint(i), after.scene.table.Min(), after.scene.table.Max(), options.clearance));
      for (size_t k = 0; k < after.scene.objects.size(); ++k) {
        if (k != i) {
          EXPECT_GE(ConvexDistance(after.WorldFootprint(i), after.WorldFootprint(k)), options.clearance - 1e-12);
        }
      }
    }
  }
  EXPECT_EQ(moves, 200);
}

TEST(SimulatedTeacher, IsDeterministicGivenTheSeed) {
  const LoadedScene scene = DefaultScene();
  const TeacherMove a = PlanTeacherMove(scene, "soup", 42, kViewer);
  const TeacherMove b = PlanTeacherMove(scene, "soup", 42, kViewer);
  const TeacherMove c = PlanTeacherMove(scene, "soup", 43, kViewer);
  EXPECT_EQ(a.after.x, b.after.x);
  EXPECT_EQ(a.after.y, b.after.y);
  EXPECT_EQ(a.after.yaw, b.after.yaw);
  EXPECT_NE(a.after.x, c.after.x);
}

TEST(SimulatedTeacher, ReportsWhenAnObjectCannotMove) {
  LoadedScene scene = DefaultScene();
  // Shrink the table to the soup can's footprint: no move keeps it on the table.
  scene.scene.table.center = {scene.scene.objects[1].x, scene.scene.objects[1].y};
  scene.scene.table.size = {0.075, 0.075};
  const TeacherMove m = PlanTeacherMove(scene, "soup", 1, kViewer);
  EXPECT_FALSE(m.ok);
  EXPECT_NE(m.error.find("no admissible move"), std::string::npos) << m.error;
  EXPECT_FALSE(PlanTeacherMove(scene, "nobody", 1, kViewer).ok);
}

}  // namespace
}  // namespace saccade::sim
