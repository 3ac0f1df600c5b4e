#pragma once
// Random scenes for evaluation: a number of objects drawn from a set of meshes, placed at random
// positions and orientations in a region of the table, none overlapping (with a clearance).
// Deterministic given the seed.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "devices/sim/scene.h"

namespace saccade::sim {

struct RandomSceneOptions {
  int objects = 5;
  Eigen::Vector2d region_min{0.72, -0.30};  ///< where object centres may stand (x, y)
  Eigen::Vector2d region_max{1.05, 0.30};
  double clearance = 0.02;  ///< metres between footprints
  /// Orientation (radians about the vertical) per mesh reference: an object listed here is turned
  /// to its yaw plus a uniform angle within +-yaw_spread; the others to a uniform random yaw.
  std::map<std::string, double> yaw;
  double yaw_spread = 0.2;
  int max_attempts = 5000;
  void Check() const;
};

/// Meshes loaded once and shared by many random scenes.
class MeshLibrary {
 public:
  /// Loads every mesh reference ("builtin:NAME", "data:ycb/...", a folder); throws SceneError.
  MeshLibrary(const std::vector<std::string>& references, const SceneLoadOptions& options = {});
  const std::vector<std::string>& references() const { return references_; }
  std::shared_ptr<const TexturedMesh> mesh(size_t i) const { return meshes_[i]; }
  const Polygon& footprint(size_t i) const { return footprints_[i]; }

 private:
  std::vector<std::string> references_;
  std::vector<std::shared_ptr<const TexturedMesh>> meshes_;
  std::vector<Polygon> footprints_;
};

/// A scene like `base` (table, lights, head) with `options.objects` distinct meshes of the library.
/// Object names are the mesh folder names. Throws SceneError when the objects do not fit.
LoadedScene RandomScene(const Scene& base, const MeshLibrary& library, uint64_t seed,
                        const RandomSceneOptions& options = {});

}  // namespace saccade::sim
