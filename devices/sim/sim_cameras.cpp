#include "devices/sim/sim_cameras.h"

namespace saccade::sim {

FrameResult SimCameras::Grab() {
  FrameResult result;
  try {
    last_ = renderer_.Render(head_.State(), ground_truth_);
  } catch (const std::exception& e) {
    result.error = std::string("simulated cameras: ") + e.what();
    return result;
  }
  for (int i = 0; i < kNumCameras; ++i)
    result.frames.images[static_cast<size_t>(i)] = last_.cameras[static_cast<size_t>(i)].color;
  result.frames.joints = last_.joints;
  result.frames.timestamp_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  result.ok = true;
  return result;
}

}  // namespace saccade::sim
