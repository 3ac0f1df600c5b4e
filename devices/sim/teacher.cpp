#include "devices/sim/teacher.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include "engine/util/hash.h"

namespace saccade::sim {

void TeacherOptions::Check() const {
  if (!(min_shift > 0 && max_shift >= min_shift))
    throw std::invalid_argument("teacher: need 0 < min_shift <= max_shift");
  if (!(max_rotation >= 0 && max_rotation <= M_PI))
    throw std::invalid_argument("teacher: max_rotation must be in [0, pi]");
  if (!(lateral_cone >= 0 && lateral_cone <= M_PI / 2))
    throw std::invalid_argument("teacher: lateral_cone must be in [0, pi/2]");
  if (clearance < 0) throw std::invalid_argument("teacher: clearance must be >= 0");
  if (max_attempts < 1) throw std::invalid_argument("teacher: max_attempts must be >= 1");
  if (!(min_visible_kept >= 0 && min_visible_kept <= 1))
    throw std::invalid_argument("teacher: min_visible_kept must be in [0, 1]");
  if (!(min_visible_shown >= 0 && min_visible_shown <= 1))
    throw std::invalid_argument("teacher: min_visible_shown must be in [0, 1]");
  if (show_max_shift < 0) throw std::invalid_argument("teacher: show_max_shift must be >= 0");
  if (visibility_attempts < 1) throw std::invalid_argument("teacher: visibility_attempts must be >= 1");
}

double TeacherMove::Shift() const { return std::hypot(after.x - before.x, after.y - before.y); }
double TeacherMove::Rotation() const { return after.yaw - before.yaw; }

TeacherMove PlanTeacherMove(const LoadedScene& loaded, const std::string& object_name, uint64_t seed,
                            const Eigen::Vector3d& viewer, const TeacherOptions& options) {
  options.Check();
  TeacherMove move;
  move.object = loaded.scene.FindObject(object_name);
  if (move.object < 0) {
    move.error = "the scene has no object named '" + object_name + "'";
    return move;
  }
  const auto index = static_cast<size_t>(move.object);
  move.before = loaded.scene.objects[index];
  std::mt19937_64 rng(Fnv1a(object_name, seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull));
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * UnitFromBits(rng()); };

  const Eigen::Vector2d to_object(move.before.x - viewer.x(), move.before.y - viewer.y());
  const Eigen::Vector2d lateral =
      to_object.norm() > 1e-9 ? Eigen::Vector2d(-to_object.y(), to_object.x()).normalized() : Eigen::Vector2d(0, 1);
  const double lateral_angle = std::atan2(lateral.y(), lateral.x());

  for (move.attempts = 1; move.attempts <= options.max_attempts; ++move.attempts) {
    const double side = rng() & 1 ? 1.0 : -1.0;
    const double angle = lateral_angle + uniform(-options.lateral_cone, options.lateral_cone) + (side < 0 ? M_PI : 0.0);
    const double shift = uniform(options.min_shift, options.max_shift);
    const double turn = uniform(-options.max_rotation, options.max_rotation);
    SceneObject candidate = move.before;
    candidate.x += shift * std::cos(angle);
    candidate.y += shift * std::sin(angle);
    candidate.yaw = std::remainder(candidate.yaw + turn, 2 * M_PI);
    const Polygon footprint = Place(loaded.footprints[index], candidate.x, candidate.y, candidate.yaw);
    if (!InsideRect(footprint, loaded.scene.table.Min(), loaded.scene.table.Max(), options.clearance)) continue;
    bool free = true;
    for (size_t k = 0; k < loaded.scene.objects.size() && free; ++k) {
      if (k != index && ConvexDistance(footprint, loaded.WorldFootprint(k)) < options.clearance) free = false;
    }
    if (!free) continue;
    move.after = candidate;
    move.ok = true;
    return move;
  }
  move.attempts = options.max_attempts;
  move.error = "no admissible move of '" + object_name + "' found in " + std::to_string(options.max_attempts) +
               " attempts (the object is hemmed in by other objects or the table's edge)";
  return move;
}

void ApplyTeacherMove(LoadedScene& scene, const TeacherMove& move) {
  if (!move.ok) throw std::invalid_argument("cannot apply a failed teacher move: " + move.error);
  scene.scene.objects.at(static_cast<size_t>(move.object)) = move.after;
}

}  // namespace saccade::sim
