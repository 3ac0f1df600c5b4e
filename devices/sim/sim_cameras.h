#pragma once
// The simulated cameras as a FrameSource: each grab renders the scene for the four cameras at the
// simulated head's current joint state. The ground truth of the last grab (object ids, depth) is
// kept for scoring; the engine never sees it.

#include <chrono>

#include "devices/sim/renderer.h"
#include "engine/session/ports.h"

namespace saccade::sim {

class SimCameras : public FrameSource {
 public:
  /// `renderer` and `head` must outlive this object.
  SimCameras(SceneRenderer& renderer, const HeadActuator& head, bool ground_truth = true)
      : renderer_(renderer), head_(head), ground_truth_(ground_truth) {}

  FrameResult Grab() override;

  /// Everything the last grab rendered, ground truth included.
  const RenderedFrames& LastRender() const { return last_; }
  /// Whether the grabs after this one render the ground truth (ids, depth) too: it costs an id
  /// pass and a depth read-back, which a caller that scores only some grabs can leave out.
  void SetGroundTruth(bool on) { ground_truth_ = on; }

 private:
  SceneRenderer& renderer_;
  const HeadActuator& head_;
  bool ground_truth_;
  RenderedFrames last_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace saccade::sim
