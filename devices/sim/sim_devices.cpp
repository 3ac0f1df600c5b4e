#include "devices/sim/sim_devices.h"

#include <filesystem>
#include <stdexcept>

namespace saccade::sim {

SimDeviceSet::SimDeviceSet(const std::string& scene_file, const std::string& head_dir, uint64_t seed)
    : scene_file_(scene_file), head_dir_(std::filesystem::absolute(head_dir).string()), head_(LoadHead(head_dir)) {
  scene_ = std::make_unique<LoadedScene>(LoadSceneFile(scene_file, head_.model));
  head_.world_from_base = scene_->scene.WorldFromHeadBase();
  renderer_ = std::make_unique<SceneRenderer>(*scene_, head_);
  sim_head_ = std::make_unique<SimHead>(head_.model, scene_->scene.joints);
  cameras_ = std::make_unique<SimCameras>(*renderer_, *sim_head_, false);
  teacher_ = std::make_unique<SimTeacher>(*scene_, *renderer_, head_, *sim_head_, "", seed);
}

void SimDeviceSet::PrepareSession(LearningOptions* /*options*/) {
  const HeadMoveResult moved = sim_head_->MoveTo(scene_->scene.joints);
  if (!moved.ok) throw std::runtime_error("the simulated head cannot take the scene's posture: " + moved.error);
}

std::string SimDeviceSet::Describe() const {
  return "simulated head, scene " + scene_file_ + " (" + std::to_string(scene_->scene.objects.size()) + " objects)";
}

void SimDeviceSet::SaveScene(const std::string& path) { SaveSceneAs(path, scene_->scene, scene_file_); }

}  // namespace saccade::sim
