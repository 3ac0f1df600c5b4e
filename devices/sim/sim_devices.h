#pragma once
// The simulated head as the controller's DeviceSet: a scene file, its VTK renderer, the simulated
// head and cameras, the simulated teacher (who moves the object the head looks at; the one
// nearest to where it looks), and the table as a person arranges it by hand (Arrangement). Made
// on the controller's worker thread, where the renderer keeps its own offscreen GL context.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "devices/sim/hand.h"
#include "devices/sim/renderer.h"
#include "devices/sim/scene.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/sim_teacher.h"
#include "engine/session/controller.h"

namespace saccade::sim {

class SimDeviceSet : public DeviceSet, public Arrangement {
 public:
  /// Throws what loading the head, the scene or its meshes throws (naming the file).
  SimDeviceSet(const std::string& scene_file, const std::string& head_dir, uint64_t seed);
  const Head& head() const override { return head_; }
  HeadActuator& actuator() override { return *sim_head_; }
  FrameSource& cameras() override { return watched_; }
  Teacher* automatic_teacher() override { return teacher_.get(); }
  std::string Describe() const override;
  std::string HeadDirectory() const override { return head_dir_; }
  /// Every session starts with the head in the scene's posture, looking at the table the scene was
  /// made for: where the last session's saccades left it may be a view of the wall, with no
  /// object there for the teacher to move.
  void PrepareSession(LearningOptions* options) override;
  /// The scene with the objects where they stand now (after the teacher's moves).
  void SaveScene(const std::string& path) override;
  Arrangement* arrangement() override { return this; }

  // Arrangement: the person's hand on the simulated table.
  TableLayout Layout() const override;
  HandMove Slide(const std::string& object, double x, double y, double yaw) override;
  HandMove LetGo(const std::string& object) override;
  std::string Add(const std::string& mesh) override;
  void Remove(const std::string& object) override;

  const LoadedScene& scene() const { return *scene_; }

 private:
  /// The cameras, noting where the objects stood when they last looked (a hand move's warnings
  /// are about the move since then).
  class WatchedCameras : public FrameSource {
   public:
    explicit WatchedCameras(SimDeviceSet& devices) : devices_(devices) {}
    FrameResult Grab() override;

   private:
    SimDeviceSet& devices_;
  };
  int IndexOrThrow(const std::string& object) const;
  HandMove Outcome(size_t index) const;
  /// Pixels of object `index` that camera `camera` sees at the head's posture.
  int PixelsSeen(size_t index, CameraId camera) const;

  HandOptions hand_;
  TeacherOptions teacher_options_;
  std::map<std::string, SceneObject> seen_;  ///< the objects as the cameras last saw them
  std::vector<std::string> addable_;
  WatchedCameras watched_{*this};

  std::string scene_file_, head_dir_;
  Head head_;
  std::unique_ptr<LoadedScene> scene_;
  std::unique_ptr<SceneRenderer> renderer_;
  std::unique_ptr<SimHead> sim_head_;
  std::unique_ptr<SimCameras> cameras_;
  std::unique_ptr<SimTeacher> teacher_;
};

}  // namespace saccade::sim
