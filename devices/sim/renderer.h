#pragma once
// Offscreen rendering of a simulated scene for the four cameras of the head (VTK, OpenGL).
//
// For a joint state it renders each camera with its calibrated intrinsics (an explicit OpenGL
// projection built from fx, fy, cx, cy, so pixel centres agree with the engine's camera model)
// and its pose from the head's forward kinematics, and, for scoring only, the ground truth: the
// object id of every pixel and its depth in metres. The four cameras share one render window (a
// 2x2 grid of viewports) so that one render call and one read-back serve all of them; the id pass
// reuses the same window with flat, unlit id colours and yields the depth buffer as well.
//
// Needs an X display (VTK 9.1 renders offscreen only through GLX); under CI use Xvfb.
// Deterministic: the same scene and joint state give identical images, noise included.

#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "devices/sim/scene.h"
#include "engine/geometry/head_model.h"

namespace saccade::sim {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Ground-truth ids: 0 where no surface is seen, 1 for the static background (table, backdrop),
/// 2 + i for object i of the scene.
inline constexpr uint16_t kIdNothing = 0;
inline constexpr uint16_t kIdBackground = 1;
inline constexpr uint16_t ObjectId(size_t object_index) { return static_cast<uint16_t>(object_index + 2); }

struct CameraRender {
  cv::Mat color;  ///< CV_8UC3 BGR
  cv::Mat ids;    ///< CV_16UC1 ground-truth id per pixel (empty without ground truth)
  cv::Mat depth;  ///< CV_32FC1 depth (z in the camera frame) in metres, 0 where nothing is seen
};

struct RenderTimings {
  double color_ms = 0;     ///< colour pass (all four cameras)
  double id_ms = 0;        ///< id pass (all four cameras)
  double readback_ms = 0;  ///< pixel and depth read-back and conversion
  double total_ms = 0;
};

struct RenderedFrames {
  std::array<CameraRender, kNumCameras> cameras;
  std::array<Isometry3d, kNumCameras> world_from_camera;
  JointState joints{};
  RenderTimings timings;
};

struct RendererOptions {
  double near_clip = 0.05;  ///< metres
  double far_clip = 10.0;   ///< metres
  /// Skip triangles that face away from the camera. Right for closed, consistently wound meshes
  /// (the YCB scans and the built-in objects; the tests check it); it saves llvmpipe's
  /// single-threaded triangle setup about a fifth of the frame.
  bool cull_back_faces = true;
  void Check() const;
};

/// True when an X display is configured (the renderer needs one).
bool HaveDisplay();

class SceneRenderer {
 public:
  /// Builds the VTK scene; throws RenderError without an X display or with unusable cameras.
  SceneRenderer(const LoadedScene& scene, const Head& head, RendererOptions options = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// Renders the four cameras at joint state q (checked against the limits).
  RenderedFrames Render(const JointState& q, bool ground_truth = true);
  /// The object ids one camera sees at joint state q (the id pass alone: ObjectId(i) for object
  /// i, 0 elsewhere), e.g. to tell how much of an object is in view.
  cv::Mat RenderIds(const JointState& q, CameraId camera);
  /// Takes the objects' poses from `scene` (same objects, e.g. after a teacher move).
  void UpdateObjectPoses(const LoadedScene& scene);
  /// The scene's last object is new (LoadedScene::Add): its actors join, posed as `scene` has it.
  void AddLastObject(const LoadedScene& scene);
  /// Object `index` went (LoadedScene::Remove, with `scene` as it is now): its actors go, and the
  /// later objects' ids go down by one, as their indices did.
  void RemoveObject(size_t index, const LoadedScene& scene);

 private:
  void SetCameras(const std::array<Isometry3d, kNumCameras>& world_from_camera);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace saccade::sim
