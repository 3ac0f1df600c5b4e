#pragma once
// What a person's hand does to the simulated table: it slides an object along the table top
// (the object stops where it would enter another one or leave the table), puts a new object on
// a free place, takes one away. Pure geometry over footprints (devices/sim/footprint.h); the
// simulated head (sim_devices.h) offers it to the window as its Arrangement.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "devices/sim/scene.h"
#include "devices/sim/teacher.h"

namespace saccade::sim {

struct HandOptions {
  /// Metres: the gap a slide keeps to another object (a hand stops at the contact; the footprint
  /// is a convex hull, a little larger than the object's base already).
  double contact_gap = 0.002;
  /// Metres: the largest step along the path between two tests of it (a thin object cannot be
  /// passed through between two tests).
  double path_step = 0.004;
  /// Radians: the same for the turn.
  double turn_step = 0.05;
  /// Metres kept free around an object put on the table.
  double place_clearance = 0.02;
  void Check() const;
};

struct SlideResult {
  SceneObject pose;  ///< where the object stands after the slide
  int touched = -1;  ///< the object it stopped at, or -1
  bool at_edge = false;
};

/// Slides object `index` of `scene` from where it stands towards `target` (position and yaw
/// together, along a straight path), as far as it goes with its footprint on the table and
/// `contact_gap` away from every other object; does not change the scene. An object that stands
/// where it touches another already (a scene file that put it there) may move away from it.
SlideResult SlideObject(const LoadedScene& scene, size_t index, const SceneObject& target,
                        const HandOptions& options = {});

/// A place for an object of footprint `footprint` (in its own frame, at yaw 0) on the table with
/// `place_clearance` to the table's edge and every object: the free one nearest `wanted`, on
/// rings around it (5 mm apart). Nothing when no place fits.
std::optional<Eigen::Vector2d> FreePlace(const LoadedScene& scene, const Polygon& footprint,
                                         const Eigen::Vector2d& wanted, const HandOptions& options = {});

/// What the simulated teacher would not have done in moving an object from `before` to
/// `after`: farther than `max_shift`, turned more than `max_rotation` (TeacherOptions).
std::vector<std::string> MoveBeyondTheTeacher(const SceneObject& before, const SceneObject& after,
                                              const TeacherOptions& teacher);

/// A name for a new object of mesh `mesh` that no object of `scene` has: the mesh's own name
/// ("builtin:soup_can" -> "soup_can", "data:ycb/011_banana" -> "011_banana"), then "_2", "_3"...
std::string NewObjectName(const Scene& scene, const std::string& mesh);

}  // namespace saccade::sim
