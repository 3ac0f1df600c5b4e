#pragma once
// Simulated scenes: a table, lights, objects standing on the table, the head and a seed.
//
// Scene file (JSON). Units: metres, radians. World: x forward from the head, y left, z up, the
// table top at z = 0. Every field but "objects" has a default; unknown fields are errors.
//   {
//     "seed": 7,                                  // randomness of the teacher and camera noise
//     "table":  {"center": [0.85, 0.0],           // centre of the table top (x, y)
//                "size": [0.9, 1.4],              // extent along x and y
//                "texture": "wood"},              // "wood" or "plain"
//     "backdrop": {"distance": 1.6,               // a textured wall beyond the table (x), or null
//                  "height": 1.5},
//     "lights": [{"position": [0.3, 0.8, 1.6], "intensity": 0.8}],   // directional, towards the table
//     "ambient": 0.35,                            // ambient light, 0..1
//     "camera_noise": 1.0,                        // Gaussian image noise, grey levels (sigma)
//     "head": {"position": [0, 0, 0.38],          // the head's base_link in the world
//              "yaw": 0.0,
//              "joints": [0.3, 0, 0, 0.1, 0.15, -0.05, 0.05]},   // JointNames() order
//     "objects": [{"name": "soup",                // unique; how commands refer to the object
//                  "mesh": "builtin:soup_can",    // builtin:NAME | data:RELATIVE | a YCB-layout folder
//                  "position": [0.85, 0.10],      // where the centre of its base stands (x, y)
//                  "yaw": 0.5}]                   // rotation about the vertical
//   }
// A "mesh" folder path is relative to the scene file; "data:" paths are relative to the data
// directory (DataDir()).

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "devices/sim/footprint.h"
#include "devices/sim/mesh.h"
#include "engine/geometry/head_model.h"

namespace saccade::sim {

/// A scene file that cannot be used; the message names the file, the field and the problem.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SceneTable {
  Eigen::Vector2d center{0.85, 0.0};
  Eigen::Vector2d size{0.9, 1.4};
  std::string texture = "wood";
  Eigen::Vector2d Min() const { return center - size / 2; }
  Eigen::Vector2d Max() const { return center + size / 2; }
};

struct SceneBackdrop {
  bool enabled = true;
  double distance = 1.6;  ///< x of the wall
  double height = 1.5;    ///< top of the wall above the table
};

struct SceneLight {
  Eigen::Vector3d position{0.3, 0.8, 1.6};
  double intensity = 0.8;
};

struct SceneObject {
  std::string name;
  std::string mesh;  ///< as written in the file
  double x = 0, y = 0, yaw = 0;
};

struct Scene {
  std::string source;  ///< file it was read from (for messages), or empty
  uint64_t seed = 1;
  SceneTable table;
  SceneBackdrop backdrop;
  std::vector<SceneLight> lights;
  double ambient = 0.35;
  double camera_noise = 1.0;
  Eigen::Vector3d head_position{0, 0, 0.38};
  double head_yaw = 0;
  JointState joints{};
  std::vector<SceneObject> objects;

  /// Index of the object with this name, or -1.
  int FindObject(const std::string& name) const;
  Isometry3d WorldFromHeadBase() const;
};

/// Parses scene JSON text. `source` names the file in messages and anchors relative mesh paths.
/// Checks types, ranges and the joint limits of `model`; does not load meshes.
Scene ParseScene(const std::string& text, const std::string& source, const HeadModel& model);
Scene ReadSceneFile(const std::string& path, const HeadModel& model);
nlohmann::json SceneToJson(const Scene& scene);
void WriteSceneFile(const std::string& path, const Scene& scene);
/// Writes `scene`, loaded from the file `loaded_from`, as the file `path` (its folder made when
/// missing): mesh folders given relative to the first file become absolute, so that the new file
/// opens them wherever it is; builtin: and data: references stay as they are.
void SaveSceneAs(const std::string& path, Scene scene, const std::string& loaded_from);

/// A scene with its meshes loaded and its geometry checked (objects inside the table, not
/// overlapping one another).
struct LoadedScene {
  Scene scene;
  std::vector<std::shared_ptr<const TexturedMesh>> meshes;  ///< per object
  std::vector<Polygon> footprints;                          ///< per object, in its own frame

  /// Appends an object (its mesh and its footprint in its own frame, as LoadObjectModel gives
  /// them); does not check the geometry.
  void Add(SceneObject object, std::shared_ptr<const TexturedMesh> mesh, Polygon footprint);
  /// Removes object `index`; the later objects' indices go down by one.
  void Remove(size_t index);

  Isometry3d WorldFromObject(size_t index) const;
  Polygon WorldFootprint(size_t index) const;
  /// Empty when every object stands inside the table and none overlaps another; otherwise a
  /// message naming the field and the problem.
  std::string GeometryProblem() const;
};

struct SceneLoadOptions {
  /// Texels per metre that textures keep (what the foveal camera resolves at the closest working
  /// distance: 1600 px/m at 1 m is about 2700 px/m at 0.6 m). 0 keeps full textures.
  double texels_per_metre = 2700.0;
};

/// An object's mesh, centred on its base, and its footprint in its own frame.
struct ObjectModel {
  std::shared_ptr<const TexturedMesh> mesh;
  Polygon footprint;
};
/// Loads the mesh of a resolved reference (ResolveMeshReference); throws MeshError.
ObjectModel LoadObjectModel(const std::string& reference, const SceneLoadOptions& options = {});

/// Loads meshes (each distinct mesh once) and checks the scene's geometry; throws SceneError.
LoadedScene LoadScene(Scene scene, const SceneLoadOptions& options = {});
LoadedScene LoadSceneFile(const std::string& path, const HeadModel& model, const SceneLoadOptions& options = {});

/// Resolves an object's "mesh" field to a folder path, or "builtin:NAME".
std::string ResolveMeshReference(const std::string& mesh, const std::string& scene_source);

}  // namespace saccade::sim
