#include "devices/sim/sim_devices.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "devices/sim/builtin_objects.h"
#include "engine/util/data_dir.h"

namespace saccade::sim {

namespace {

/// What can be put on the table: the built-in objects, and the YCB objects when the data is there.
std::vector<std::string> AddableMeshes() {
  std::vector<std::string> meshes;
  for (const std::string& name : BuiltinObjectNames()) meshes.push_back("builtin:" + name);
  namespace fs = std::filesystem;
  if (const auto ycb = FindData("ycb")) {
    std::vector<std::string> found;
    std::error_code error;
    for (const auto& entry : fs::directory_iterator(*ycb, error))
      if (fs::exists(entry.path() / "textured.obj")) found.push_back("data:ycb/" + entry.path().filename().string());
    std::sort(found.begin(), found.end());
    meshes.insert(meshes.end(), found.begin(), found.end());
  }
  return meshes;
}

}  // namespace

SimDeviceSet::SimDeviceSet(const std::string& scene_file, const std::string& head_dir, uint64_t seed)
    : scene_file_(scene_file), head_dir_(std::filesystem::absolute(head_dir).string()), head_(LoadHead(head_dir)) {
  scene_ = std::make_unique<LoadedScene>(LoadSceneFile(scene_file, head_.model));
  head_.world_from_base = scene_->scene.WorldFromHeadBase();
  renderer_ = std::make_unique<SceneRenderer>(*scene_, head_);
  sim_head_ = std::make_unique<SimHead>(head_.model, scene_->scene.joints);
  cameras_ = std::make_unique<SimCameras>(*renderer_, *sim_head_, false);
  teacher_ = std::make_unique<SimTeacher>(*scene_, *renderer_, head_, *sim_head_, "", seed, teacher_options_);
  addable_ = AddableMeshes();
  for (const SceneObject& o : scene_->scene.objects) seen_[o.name] = o;
}

FrameResult SimDeviceSet::WatchedCameras::Grab() {
  FrameResult result = devices_.cameras_->Grab();
  if (result.ok) {
    devices_.seen_.clear();
    for (const SceneObject& o : devices_.scene_->scene.objects) devices_.seen_[o.name] = o;
  }
  return result;
}

void SimDeviceSet::PrepareSession(LearningOptions* /*options*/) {
  const HeadMoveResult moved = sim_head_->MoveTo(scene_->scene.joints);
  if (!moved.ok) throw std::runtime_error("the simulated head cannot take the scene's posture: " + moved.error);
}

std::string SimDeviceSet::Describe() const {
  return "simulated head, scene " + scene_file_ + " (" + std::to_string(scene_->scene.objects.size()) + " objects)";
}

void SimDeviceSet::SaveScene(const std::string& path) { SaveSceneAs(path, scene_->scene, scene_file_); }

TableLayout SimDeviceSet::Layout() const {
  TableLayout layout;
  layout.min = scene_->scene.table.Min();
  layout.max = scene_->scene.table.Max();
  for (size_t i = 0; i < scene_->scene.objects.size(); ++i) {
    const SceneObject& o = scene_->scene.objects[i];
    layout.objects.push_back({o.name, o.mesh, o.x, o.y, o.yaw, scene_->WorldFootprint(i)});
  }
  layout.addable = addable_;
  return layout;
}

int SimDeviceSet::IndexOrThrow(const std::string& object) const {
  const int index = scene_->scene.FindObject(object);
  if (index < 0) throw std::invalid_argument("the table has no object named '" + object + "'");
  return index;
}

HandMove SimDeviceSet::Outcome(size_t index) const {
  const SceneObject& o = scene_->scene.objects[index];
  HandMove move;
  move.object = o.name;
  move.x = o.x;
  move.y = o.y;
  move.yaw = o.yaw;
  return move;
}

HandMove SimDeviceSet::Slide(const std::string& object, double x, double y, double yaw) {
  const auto index = static_cast<size_t>(IndexOrThrow(object));
  SceneObject target = scene_->scene.objects[index];
  target.x = x;
  target.y = y;
  target.yaw = yaw;
  const SlideResult slid = SlideObject(*scene_, index, target, hand_);
  scene_->scene.objects[index] = slid.pose;
  renderer_->UpdateObjectPoses(*scene_);
  HandMove move = Outcome(index);
  if (slid.touched >= 0)
    move.stopped_by = scene_->scene.objects[static_cast<size_t>(slid.touched)].name;
  else if (slid.at_edge)
    move.stopped_by = "the table's edge";
  return move;
}

int SimDeviceSet::PixelsSeen(size_t index, CameraId camera) const {
  return cv::countNonZero(renderer_->RenderIds(sim_head_->State(), camera) == ObjectId(index));
}

HandMove SimDeviceSet::LetGo(const std::string& object) {
  const auto index = static_cast<size_t>(IndexOrThrow(object));
  HandMove move = Outcome(index);
  move.left_view = renderer_->Render(sim_head_->State(), false).cameras[Index(CameraId::kPeripheralLeft)].color;
  const auto seen = seen_.find(object);
  if (seen == seen_.end()) return move;  // put on the table since the cameras last looked
  move.warnings = MoveBeyondTheTeacher(seen->second, scene_->scene.objects[index], teacher_options_);
  const int left = PixelsSeen(index, CameraId::kPeripheralLeft);
  if (left == 0 && PixelsSeen(index, CameraId::kPeripheralRight) == 0) {
    move.warnings.push_back("no camera sees it now: the session cannot follow it out of every camera's view");
    return move;
  }
  // As the simulated teacher checks it: the share of the object the left peripheral camera still
  // sees of what it saw before the move.
  const SceneObject now = scene_->scene.objects[index];
  scene_->scene.objects[index] = seen->second;
  renderer_->UpdateObjectPoses(*scene_);
  const int before = PixelsSeen(index, CameraId::kPeripheralLeft);
  scene_->scene.objects[index] = now;
  renderer_->UpdateObjectPoses(*scene_);
  if (before > 0 && left < teacher_options_.min_visible_kept * before) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the left peripheral camera sees %.0f %% of what it saw of it before (behind another object, or at "
                  "the edge of the view): the simulated teacher keeps %.0f %% in view",
                  100.0 * left / before, 100 * teacher_options_.min_visible_kept);
    move.warnings.emplace_back(text);
  }
  return move;
}

std::string SimDeviceSet::Add(const std::string& mesh) {
  ObjectModel model;
  try {
    model = LoadObjectModel(ResolveMeshReference(mesh, scene_file_));
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot put '" + mesh + "' on the table: " + e.what());
  }
  // As near as there is room to where the left peripheral camera's optical axis meets the table
  // (the middle of what the head sees), else the table's centre.
  const Isometry3d camera = head_.WorldFromCamera(CameraId::kPeripheralLeft, sim_head_->State());
  const Eigen::Vector3d axis = camera.linear().col(2);
  Eigen::Vector2d wanted = scene_->scene.table.center;
  if (axis.z() < -1e-6) {
    const Eigen::Vector3d hit = camera.translation() - camera.translation().z() / axis.z() * axis;
    wanted = hit.head<2>();
  }
  const auto place = FreePlace(*scene_, model.footprint, wanted, hand_);
  if (!place) throw std::runtime_error("cannot put '" + mesh + "' on the table: there is no room left for it");
  SceneObject object;
  object.name = NewObjectName(scene_->scene, mesh);
  object.mesh = mesh;
  object.x = place->x();
  object.y = place->y();
  scene_->Add(object, model.mesh, model.footprint);
  renderer_->AddLastObject(*scene_);
  return object.name;
}

void SimDeviceSet::Remove(const std::string& object) {
  const auto index = static_cast<size_t>(IndexOrThrow(object));
  scene_->Remove(index);
  renderer_->RemoveObject(index, *scene_);
  seen_.erase(object);
}

}  // namespace saccade::sim
