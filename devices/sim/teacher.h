#pragma once
// The simulated teacher: moves one object the way the paper's teacher did ("mainly laterally to
// the image plane with small rotations"): a shift of 3-10 cm whose direction lies within a cone
// around the lateral direction (perpendicular to the line from the head to the object, in the
// table plane), and a rotation about the vertical of up to 20 degrees. The object never ends up
// overlapping another object (with a clearance) nor off the table. Deterministic given the seed.
// SimTeacher keeps the object in view, and shows a half-hidden one in full, pulling it out of
// where lateral moves cannot show it (TeacherOptions below).

#include <cstdint>
#include <string>

#include "devices/sim/scene.h"

namespace saccade::sim {

struct TeacherOptions {
  double min_shift = 0.03;                    ///< metres, smallest displacement of the object
  double max_shift = 0.10;                    ///< metres, largest displacement
  double max_rotation = 20.0 * M_PI / 180.0;  ///< radians, largest rotation about the vertical
  double lateral_cone = 30.0 * M_PI / 180.0;  ///< radians, largest angle between shift and lateral
  double clearance = 0.01;                    ///< metres kept free to other objects and the table's edge
  int max_attempts = 500;                     ///< random proposals tried before giving up
  /// The simulated teacher (SimTeacher) keeps the object in view, as the paper's teacher did: a
  /// move after which the left peripheral camera sees less than this fraction of the object's
  /// pixels it saw before is replaced by another (0: no check), up to `visibility_attempts`
  /// moves; of those, the one that hides least is made.
  double min_visible_kept = 0.7;
  int visibility_attempts = 20;
  /// And it shows a half-hidden object in full, as the paper's teacher did ("there were some
  /// occlusions present at times, but eventually each object was shown in full extent"): when the
  /// camera sees less than this fraction of the object's pixels (those it would see with the
  /// other objects away), of the `visibility_attempts` moves the one after which it sees most of
  /// the object is made (the first that shows this fraction of it); 0: no check.
  double min_visible_shown = 0.85;
  /// metres: a half-hidden object that none of those moves shows in full, wedged between others
  /// or behind a larger one, is pulled out into view as that teacher would: of another
  /// `visibility_attempts` moves in any direction, the k-th reaching up to k / visibility_attempts
  /// of the way from `max_shift` to this far (or `max_shift`, if further), the first that shows
  /// it (else the one that shows most of it) is made, so that the move is no longer than it needs
  /// to be. 0: none.
  double show_max_shift = 0.25;
  void Check() const;
};

struct TeacherMove {
  bool ok = false;
  std::string error;  ///< why no move was possible
  int object = -1;    ///< index in the scene
  SceneObject before, after;
  int attempts = 0;         ///< proposals drawn until one was admissible
  double Shift() const;     ///< metres moved
  double Rotation() const;  ///< radians turned (signed)
};

/// Plans a move of `object_name` in `scene`, seen from `viewer` (world position of the head);
/// does not change the scene. The random stream is a function of (seed, object name).
TeacherMove PlanTeacherMove(const LoadedScene& scene, const std::string& object_name, uint64_t seed,
                            const Eigen::Vector3d& viewer, const TeacherOptions& options = {});

/// Applies a planned move to the scene.
void ApplyTeacherMove(LoadedScene& scene, const TeacherMove& move);

}  // namespace saccade::sim
