#pragma once
// The simulated head as the controller's DeviceSet: a scene file, its VTK renderer, the simulated
// head and cameras, and the simulated teacher (who moves the object the head looks at; the one
// nearest to where it looks). Made on
// the controller's worker thread, where the renderer keeps its own offscreen GL context.

#include <memory>
#include <string>

#include "devices/sim/renderer.h"
#include "devices/sim/scene.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/sim_teacher.h"
#include "engine/session/controller.h"

namespace saccade::sim {

class SimDeviceSet : public DeviceSet {
 public:
  /// Throws what loading the head, the scene or its meshes throws (naming the file).
  SimDeviceSet(const std::string& scene_file, const std::string& head_dir, uint64_t seed);
  const Head& head() const override { return head_; }
  HeadActuator& actuator() override { return *sim_head_; }
  FrameSource& cameras() override { return *cameras_; }
  Teacher* automatic_teacher() override { return teacher_.get(); }
  std::string Describe() const override;
  std::string HeadDirectory() const override { return head_dir_; }
  /// Every session starts with the head in the scene's posture, looking at the table the scene was
  /// made for: where the last session's saccades left it may be a view of the wall, with no
  /// object there for the teacher to move.
  void PrepareSession(LearningOptions* options) override;
  /// The scene with the objects where they stand now (after the teacher's moves).
  void SaveScene(const std::string& path) override;

 private:
  std::string scene_file_, head_dir_;
  Head head_;
  std::unique_ptr<LoadedScene> scene_;
  std::unique_ptr<SceneRenderer> renderer_;
  std::unique_ptr<SimHead> sim_head_;
  std::unique_ptr<SimCameras> cameras_;
  std::unique_ptr<SimTeacher> teacher_;
};

}  // namespace saccade::sim
