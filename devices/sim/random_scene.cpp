#include "devices/sim/random_scene.h"

#include <filesystem>
#include <random>
#include <stdexcept>

#include "engine/util/hash.h"

namespace saccade::sim {

void RandomSceneOptions::Check() const {
  if (objects < 1) throw std::invalid_argument("random scene: objects must be >= 1");
  if (!(region_max.x() > region_min.x() && region_max.y() > region_min.y())) {
    throw std::invalid_argument("random scene: empty region");
  }
  if (clearance < 0 || max_attempts < 1) throw std::invalid_argument("random scene: bad clearance or attempts");
  if (!(yaw_spread >= 0)) throw std::invalid_argument("random scene: yaw_spread must not be negative");
}

MeshLibrary::MeshLibrary(const std::vector<std::string>& references, const SceneLoadOptions& options)
    : references_(references) {
  Scene scene;
  scene.source = "mesh library";
  scene.table.size = {100, 100};
  scene.backdrop.enabled = false;
  for (size_t i = 0; i < references.size(); ++i) {
    scene.objects.push_back({"m" + std::to_string(i), references[i], 3.0 * static_cast<double>(i) - 40.0, 0.0, 0.0});
  }
  const LoadedScene loaded = LoadScene(scene, options);
  meshes_ = loaded.meshes;
  footprints_ = loaded.footprints;
}

LoadedScene RandomScene(const Scene& base, const MeshLibrary& library, uint64_t seed,
                        const RandomSceneOptions& options) {
  options.Check();
  const size_t n = library.references().size();
  if (static_cast<size_t>(options.objects) > n) throw SceneError("random scene: more objects asked for than meshes");
  std::mt19937_64 rng(Fnv1a("random scene", seed));
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * UnitFromBits(rng()); };
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  for (size_t i = n - 1; i > 0; --i) std::swap(order[i], order[static_cast<size_t>(rng() % (i + 1))]);
  LoadedScene out;
  out.scene = base;
  out.scene.source = base.source.empty() ? "random scene " + std::to_string(seed) : base.source;
  out.scene.objects.clear();
  out.scene.seed = seed;
  std::vector<Polygon> placed;
  for (int k = 0; k < options.objects; ++k) {
    const size_t m = order[static_cast<size_t>(k)];
    bool done = false;
    for (int attempt = 0; attempt < options.max_attempts && !done; ++attempt) {
      const double x = uniform(options.region_min.x(), options.region_max.x());
      const double y = uniform(options.region_min.y(), options.region_max.y());
      const auto fixed = options.yaw.find(library.references()[m]);
      const double yaw = fixed == options.yaw.end() ? uniform(-M_PI, M_PI)
                                                    : fixed->second + uniform(-options.yaw_spread, options.yaw_spread);
      const Polygon f = Place(library.footprint(m), x, y, yaw);
      if (!InsideRect(f, base.table.Min(), base.table.Max(), options.clearance)) continue;
      bool free = true;
      for (const auto& other : placed) free = free && ConvexDistance(f, other) >= options.clearance;
      if (!free) continue;
      const std::string ref = library.references()[m];
      const std::string name = std::filesystem::path(ref).filename().string();
      out.scene.objects.push_back({name.empty() ? ref : name, ref, x, y, yaw});
      out.meshes.push_back(library.mesh(m));
      out.footprints.push_back(library.footprint(m));
      placed.push_back(f);
      done = true;
    }
    if (!done)
      throw SceneError("random scene " + std::to_string(seed) + ": no free place for object " + std::to_string(k));
  }
  return out;
}

}  // namespace saccade::sim
