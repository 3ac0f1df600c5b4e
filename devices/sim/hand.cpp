#include "devices/sim/hand.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace saccade::sim {

void HandOptions::Check() const {
  if (contact_gap < 0) throw std::invalid_argument("hand: contact_gap must be >= 0");
  if (!(path_step > 0) || !(turn_step > 0)) throw std::invalid_argument("hand: path_step and turn_step must be > 0");
  if (place_clearance < 0) throw std::invalid_argument("hand: place_clearance must be >= 0");
}

namespace {

/// The object `index` would stand at `pose`: whether it fits, and what it would not fit against.
struct Fit {
  bool ok = true;
  int touched = -1;
  bool at_edge = false;
};

/// Every object's footprint where it stands (the others do not move while one slides).
std::vector<Polygon> WorldFootprints(const LoadedScene& scene) {
  std::vector<Polygon> out;
  out.reserve(scene.scene.objects.size());
  for (size_t k = 0; k < scene.scene.objects.size(); ++k) out.push_back(scene.WorldFootprint(k));
  return out;
}

Fit FitAt(const LoadedScene& scene, size_t index, const SceneObject& pose, const std::vector<Polygon>& others,
          const std::vector<double>& gap_before, double gap) {
  const Polygon footprint = Place(scene.footprints[index], pose.x, pose.y, pose.yaw);
  Fit fit;
  if (!InsideRect(footprint, scene.scene.table.Min(), scene.scene.table.Max())) {
    fit.ok = false;
    fit.at_edge = true;
    return fit;
  }
  for (size_t k = 0; k < others.size(); ++k) {
    if (k == index) continue;
    // Inside the other, or too near it, unless it stood nearer at the start and does not come
    // nearer still.
    const double d = ConvexDistance(footprint, others[k]);
    if (ConvexOverlap(footprint, others[k]) || (d < gap && d < gap_before[k] - 1e-9)) {
      fit.ok = false;
      fit.touched = static_cast<int>(k);
      return fit;
    }
  }
  return fit;
}

SceneObject Between(const SceneObject& a, const SceneObject& b, double t) {
  SceneObject p = a;
  p.x = a.x + t * (b.x - a.x);
  p.y = a.y + t * (b.y - a.y);
  p.yaw = a.yaw + t * (b.yaw - a.yaw);
  return p;
}

}  // namespace

SlideResult SlideObject(const LoadedScene& scene, size_t index, const SceneObject& target, const HandOptions& options) {
  options.Check();
  if (index >= scene.scene.objects.size()) throw std::out_of_range("SlideObject: no object " + std::to_string(index));
  const SceneObject start = scene.scene.objects[index];
  SceneObject goal = target;
  goal.name = start.name;
  goal.mesh = start.mesh;
  // The shorter way round.
  goal.yaw = start.yaw + std::remainder(target.yaw - start.yaw, 2 * M_PI);
  const std::vector<Polygon> others = WorldFootprints(scene);
  std::vector<double> gap_before(others.size(), 0);
  for (size_t k = 0; k < others.size(); ++k)
    if (k != index) gap_before[k] = ConvexDistance(others[index], others[k]);

  const double length = std::hypot(goal.x - start.x, goal.y - start.y);
  const int steps = std::max(1, static_cast<int>(std::ceil(std::max(
                                    length / options.path_step, std::abs(goal.yaw - start.yaw) / options.turn_step))));
  SlideResult result;
  result.pose = start;
  double free_t = 0;
  for (int i = 1; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const Fit fit = FitAt(scene, index, Between(start, goal, t), others, gap_before, options.contact_gap);
    if (fit.ok) {
      free_t = t;
      continue;
    }
    // The contact lies between the last free step and this one: halve the interval.
    double lo = free_t, hi = t;
    for (int j = 0; j < 12; ++j) {
      const double mid = 0.5 * (lo + hi);
      (FitAt(scene, index, Between(start, goal, mid), others, gap_before, options.contact_gap).ok ? lo : hi) = mid;
    }
    result.pose = Between(start, goal, lo);
    result.touched = fit.touched;
    result.at_edge = fit.at_edge;
    result.pose.yaw = std::remainder(result.pose.yaw, 2 * M_PI);
    return result;
  }
  result.pose = goal;
  result.pose.yaw = std::remainder(goal.yaw, 2 * M_PI);
  return result;
}

std::optional<Eigen::Vector2d> FreePlace(const LoadedScene& scene, const Polygon& footprint,
                                         const Eigen::Vector2d& wanted, const HandOptions& options) {
  options.Check();
  const SceneTable& table = scene.scene.table;
  const std::vector<Polygon> others = WorldFootprints(scene);
  const double reach = table.size.norm();
  constexpr double kRing = 0.005;
  for (double r = 0; r <= reach; r += kRing) {
    // About a step of kRing along each ring.
    const int around = r == 0 ? 1 : static_cast<int>(std::ceil(2 * M_PI * r / kRing));
    for (int i = 0; i < around; ++i) {
      const double a = 2 * M_PI * i / around;
      const Eigen::Vector2d at = wanted + r * Eigen::Vector2d(std::cos(a), std::sin(a));
      const Polygon placed = Place(footprint, at.x(), at.y(), 0);
      if (!InsideRect(placed, table.Min(), table.Max(), options.place_clearance)) continue;
      bool free = true;
      for (size_t k = 0; k < others.size() && free; ++k)
        free = ConvexDistance(placed, others[k]) >= options.place_clearance;
      if (free) return at;
    }
  }
  return std::nullopt;
}

std::vector<std::string> MoveBeyondTheTeacher(const SceneObject& before, const SceneObject& after,
                                              const TeacherOptions& teacher) {
  std::vector<std::string> warnings;
  char text[240];
  const double shift = std::hypot(after.x - before.x, after.y - before.y);
  if (shift > teacher.max_shift) {
    std::snprintf(text, sizeof text,
                  "moved %.1f cm: the simulated teacher moves an object %.0f cm at most, and the head may not find it "
                  "so far from where it looked",
                  100 * shift, 100 * teacher.max_shift);
    warnings.emplace_back(text);
  }
  const double turn = std::abs(std::remainder(after.yaw - before.yaw, 2 * M_PI));
  if (turn > teacher.max_rotation) {
    std::snprintf(text, sizeof text,
                  "turned %.0f deg: the simulated teacher turns an object %.0f deg at most, and the features of a side "
                  "the cameras did not see cannot follow it",
                  turn * 180 / M_PI, teacher.max_rotation * 180 / M_PI);
    warnings.emplace_back(text);
  }
  return warnings;
}

std::string NewObjectName(const Scene& scene, const std::string& mesh) {
  std::string base = mesh;
  if (base.rfind("builtin:", 0) == 0) {
    base = base.substr(8);
  } else {
    while (!base.empty() && base.back() == '/') base.pop_back();
    base = std::filesystem::path(base).filename().string();
  }
  if (base.empty()) base = "object";
  std::string name = base;
  for (int n = 2; scene.FindObject(name) >= 0; ++n) name = base + "_" + std::to_string(n);
  return name;
}

}  // namespace saccade::sim
