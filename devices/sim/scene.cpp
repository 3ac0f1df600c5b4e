#include "devices/sim/scene.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "devices/sim/builtin_objects.h"
#include "engine/util/data_dir.h"

namespace saccade::sim {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// Reads one JSON object strictly: typed getters that name the field on error, and a final check
/// that no unknown field is left.
class Reader {
 public:
  Reader(const json& j, std::string path, const std::string& source) : j_(j), path_(std::move(path)), source_(source) {
    if (!j_.is_object()) Fail(path_.empty() ? "(top level)" : path_, "must be a JSON object");
  }
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw SceneError(source_ + ": field '" + field + "': " + what);
  }
  std::string Field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool Has(const std::string& key) {
    used_.insert(key);
    return j_.contains(key) && !j_.at(key).is_null();
  }
  const json& Get(const std::string& key) {
    if (!Has(key)) Fail(Field(key), "missing");
    return j_.at(key);
  }
  double Number(const std::string& key, double lo, double hi) {
    const json& v = Get(key);
    if (!v.is_number()) Fail(Field(key), "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi) {
      std::ostringstream out;
      out << "value " << d << " is outside [" << lo << ", " << hi << "]";
      Fail(Field(key), out.str());
    }
    return d;
  }
  std::string String(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_string()) Fail(Field(key), "must be a string");
    return v.get<std::string>();
  }
  std::vector<double> Numbers(const std::string& key, size_t n) {
    const json& v = Get(key);
    if (!v.is_array() || v.size() != n) Fail(Field(key), "must be an array of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    for (const auto& e : v) {
      if (!e.is_number() || !std::isfinite(e.get<double>()))
        Fail(Field(key), "must be an array of " + std::to_string(n) + " numbers");
      out.push_back(e.get<double>());
    }
    return out;
  }
  void Done() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!used_.count(it.key())) Fail(Field(it.key()), "unknown field");
    }
  }

 private:
  const json& j_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

}  // namespace

int Scene::FindObject(const std::string& name) const {
  for (size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Isometry3d Scene::WorldFromHeadBase() const { return MakeIsometry(head_position, 0, 0, head_yaw); }

Scene ParseScene(const std::string& text, const std::string& source, const HeadModel& model) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number too large
    throw SceneError(source + ": invalid JSON: " + e.what());
  }
  Scene scene;
  scene.source = source;
  Reader top(root, "", source);
  if (top.Has("seed")) {
    const json& s = top.Get("seed");
    if (!s.is_number_integer() || s.get<long long>() < 0) top.Fail("seed", "must be a non-negative integer");
    scene.seed = s.get<uint64_t>();
  }
  if (top.Has("table")) {
    Reader t(top.Get("table"), "table", source);
    if (t.Has("center")) {
      auto c = t.Numbers("center", 2);
      scene.table.center = {c[0], c[1]};
    }
    if (t.Has("size")) {
      auto s = t.Numbers("size", 2);
      if (s[0] <= 0.1 || s[1] <= 0.1 || s[0] > 10 || s[1] > 10)
        t.Fail("table.size", "each side must be in (0.1, 10] m");
      scene.table.size = {s[0], s[1]};
    }
    if (t.Has("texture")) {
      scene.table.texture = t.String("texture");
      if (scene.table.texture != "wood" && scene.table.texture != "plain")
        t.Fail("table.texture", "must be \"wood\" or \"plain\"");
    }
    t.Done();
  }
  if (top.Has("backdrop")) {
    Reader b(top.Get("backdrop"), "backdrop", source);
    if (b.Has("distance")) scene.backdrop.distance = b.Number("distance", 0.2, 20.0);
    if (b.Has("height")) scene.backdrop.height = b.Number("height", 0.1, 10.0);
    b.Done();
  } else if (root.contains("backdrop")) {
    scene.backdrop.enabled = false;  // "backdrop": null
  }
  if (top.Has("lights")) {
    const json& lights = top.Get("lights");
    if (!lights.is_array() || lights.empty() || lights.size() > 8)
      top.Fail("lights", "must be an array of 1 to 8 lights");
    for (size_t i = 0; i < lights.size(); ++i) {
      Reader l(lights[i], "lights[" + std::to_string(i) + "]", source);
      SceneLight light;
      auto p = l.Numbers("position", 3);
      light.position = {p[0], p[1], p[2]};
      if (l.Has("intensity")) light.intensity = l.Number("intensity", 0.0, 4.0);
      l.Done();
      scene.lights.push_back(light);
    }
  } else {
    scene.lights = {SceneLight{{0.3, 0.8, 1.6}, 0.75}, SceneLight{{0.2, -0.9, 1.2}, 0.35}};
  }
  if (top.Has("ambient")) scene.ambient = top.Number("ambient", 0.0, 1.0);
  if (top.Has("camera_noise")) scene.camera_noise = top.Number("camera_noise", 0.0, 50.0);
  if (top.Has("head")) {
    Reader h(top.Get("head"), "head", source);
    if (h.Has("position")) {
      auto p = h.Numbers("position", 3);
      scene.head_position = {p[0], p[1], p[2]};
    }
    if (h.Has("yaw")) scene.head_yaw = h.Number("yaw", -M_PI, M_PI);
    if (h.Has("joints")) {
      auto q = h.Numbers("joints", kNumJoints);
      std::copy(q.begin(), q.end(), scene.joints.begin());
      if (std::string problem = model.LimitViolation(scene.joints); !problem.empty()) h.Fail("head.joints", problem);
    }
    h.Done();
  }
  const json& objects = top.Get("objects");
  if (!objects.is_array()) top.Fail("objects", "must be an array");
  std::set<std::string> names;
  for (size_t i = 0; i < objects.size(); ++i) {
    const std::string path = "objects[" + std::to_string(i) + "]";
    Reader o(objects[i], path, source);
    SceneObject obj;
    obj.name = o.String("name");
    if (obj.name.empty()) o.Fail(path + ".name", "must not be empty");
    if (!names.insert(obj.name).second) o.Fail(path + ".name", "'" + obj.name + "' is used by another object");
    obj.mesh = o.String("mesh");
    auto p = o.Numbers("position", 2);
    obj.x = p[0];
    obj.y = p[1];
    if (o.Has("yaw")) obj.yaw = o.Number("yaw", -2 * M_PI, 2 * M_PI);
    o.Done();
    scene.objects.push_back(obj);
  }
  top.Done();
  return scene;
}

Scene ReadSceneFile(const std::string& path, const HeadModel& model) {
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseScene(text.str(), path, model);
}

json SceneToJson(const Scene& s) {
  json j;
  j["seed"] = s.seed;
  j["table"] = {{"center", {s.table.center.x(), s.table.center.y()}},
                {"size", {s.table.size.x(), s.table.size.y()}},
                {"texture", s.table.texture}};
  if (s.backdrop.enabled) {
    j["backdrop"] = {{"distance", s.backdrop.distance}, {"height", s.backdrop.height}};
  } else {
    j["backdrop"] = nullptr;
  }
  j["lights"] = json::array();
  for (const auto& l : s.lights) {
    j["lights"].push_back({{"position", {l.position.x(), l.position.y(), l.position.z()}}, {"intensity", l.intensity}});
  }
  j["ambient"] = s.ambient;
  j["camera_noise"] = s.camera_noise;
  j["head"] = {{"position", {s.head_position.x(), s.head_position.y(), s.head_position.z()}},
               {"yaw", s.head_yaw},
               {"joints", s.joints}};
  j["objects"] = json::array();
  for (const auto& o : s.objects) {
    j["objects"].push_back({{"name", o.name}, {"mesh", o.mesh}, {"position", {o.x, o.y}}, {"yaw", o.yaw}});
  }
  return j;
}

void WriteSceneFile(const std::string& path, const Scene& scene) {
  std::ofstream out(path);
  if (!out) throw SceneError(path + ": cannot write the scene file");
  out << SceneToJson(scene).dump(2) << "\n";
  if (!out) throw SceneError(path + ": writing the scene file failed");
}

void SaveSceneAs(const std::string& path, Scene scene, const std::string& loaded_from) {
  for (auto& o : scene.objects) {
    if (o.mesh.rfind("builtin:", 0) == 0 || o.mesh.rfind("data:", 0) == 0) continue;
    o.mesh = fs::absolute(ResolveMeshReference(o.mesh, loaded_from)).lexically_normal().string();
  }
  std::error_code error;
  if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path(), error);
  if (error) throw SceneError(path + ": cannot create its folder: " + error.message());
  WriteSceneFile(path, scene);
}

std::string ResolveMeshReference(const std::string& mesh, const std::string& scene_source) {
  if (mesh.rfind("builtin:", 0) == 0) return mesh;
  if (mesh.rfind("data:", 0) == 0) return (fs::path(DataDir()) / mesh.substr(5)).string();
  const fs::path p(mesh);
  if (p.is_absolute() || scene_source.empty()) return p.string();
  return (fs::path(scene_source).parent_path() / p).string();
}

Isometry3d LoadedScene::WorldFromObject(size_t index) const {
  const SceneObject& o = scene.objects[index];
  return MakeIsometry({o.x, o.y, 0.0}, 0, 0, o.yaw);
}

Polygon LoadedScene::WorldFootprint(size_t index) const {
  const SceneObject& o = scene.objects[index];
  return Place(footprints[index], o.x, o.y, o.yaw);
}

std::string LoadedScene::GeometryProblem() const {
  const auto& objs = scene.objects;
  for (size_t i = 0; i < objs.size(); ++i) {
    const Polygon fi = WorldFootprint(i);
    if (!InsideRect(fi, scene.table.Min(), scene.table.Max())) {
      return "field 'objects[" + std::to_string(i) + "].position': object '" + objs[i].name +
             "' does not stand entirely on the table";
    }
    for (size_t k = 0; k < i; ++k) {
      if (ConvexOverlap(fi, WorldFootprint(k))) {
        return "field 'objects[" + std::to_string(i) + "].position': object '" + objs[i].name + "' overlaps object '" +
               objs[k].name + "'";
      }
    }
  }
  if (scene.backdrop.enabled && scene.backdrop.distance <= scene.table.Max().x()) {
    return "field 'backdrop.distance': the backdrop must stand beyond the far edge of the table (x > " +
           std::to_string(scene.table.Max().x()) + ")";
  }
  return {};
}

ObjectModel LoadObjectModel(const std::string& reference, const SceneLoadOptions& options) {
  MeshLoadOptions mesh_options;
  mesh_options.texels_per_metre = options.texels_per_metre;
  auto mesh =
      std::make_shared<TexturedMesh>(reference.rfind("builtin:", 0) == 0 ? MakeBuiltinObject(reference.substr(8))
                                                                         : LoadObjectFolder(reference, mesh_options));
  mesh->CentreOnBase();
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(mesh->positions.size());
  for (const auto& p : mesh->positions) xy.emplace_back(p.x(), p.y());
  return {std::move(mesh), ConvexHull(xy)};
}

void LoadedScene::Add(SceneObject object, std::shared_ptr<const TexturedMesh> mesh, Polygon footprint) {
  scene.objects.push_back(std::move(object));
  meshes.push_back(std::move(mesh));
  footprints.push_back(std::move(footprint));
}

void LoadedScene::Remove(size_t index) {
  if (index >= scene.objects.size()) throw std::out_of_range("LoadedScene::Remove: no object " + std::to_string(index));
  scene.objects.erase(scene.objects.begin() + static_cast<long>(index));
  meshes.erase(meshes.begin() + static_cast<long>(index));
  footprints.erase(footprints.begin() + static_cast<long>(index));
}

LoadedScene LoadScene(Scene scene, const SceneLoadOptions& options) {
  LoadedScene out;
  std::map<std::string, ObjectModel> cache;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const std::string ref = ResolveMeshReference(scene.objects[i].mesh, scene.source);
    auto it = cache.find(ref);
    if (it == cache.end()) {
      try {
        it = cache.emplace(ref, LoadObjectModel(ref, options)).first;
      } catch (const MeshError& e) {
        throw SceneError(scene.source + ": field 'objects[" + std::to_string(i) + "].mesh': " + e.what());
      }
    }
    out.meshes.push_back(it->second.mesh);
    out.footprints.push_back(it->second.footprint);
  }
  out.scene = std::move(scene);
  if (std::string problem = out.GeometryProblem(); !problem.empty())
    throw SceneError(out.scene.source + ": " + problem);
  return out;
}

LoadedScene LoadSceneFile(const std::string& path, const HeadModel& model, const SceneLoadOptions& options) {
  return LoadScene(ReadSceneFile(path, model), options);
}

}  // namespace saccade::sim
