#pragma once
// Stand-in devices for the engine's session tests (no simulator): a head that goes where it is
// told at once, and cameras that see grey noise (no objects) or fail once unplugged.

#include <atomic>
#include <opencv2/core.hpp>

#include "engine/session/ports.h"

namespace saccade::stand_in {

class StillHead : public HeadActuator {
 public:
  explicit StillHead(const HeadModel& model) : model_(model) {}
  JointState State() const override { return q_; }
  const std::array<JointLimit, kNumJoints>& Limits() const override { return model_.limits(); }
  HeadMoveResult MoveTo(const JointState& target) override {
    q_ = target;
    return {true, "", q_, 0.1};
  }

 private:
  const HeadModel& model_;
  JointState q_ = {0.22, 0.0, 0.0, 0.16, 0.13, -0.048, 0.048};
};

/// Grey noise images (no objects), or an error once unplugged.
class NoiseCameras : public FrameSource {
 public:
  explicit NoiseCameras(const HeadActuator& head) : head_(head) {}
  FrameResult Grab() override {
    FrameResult r;
    if (unplugged) {
      r.error = "/dev/video2 disappeared";
      return r;
    }
    for (auto& image : r.frames.images) {
      image = cv::Mat(480, 640, CV_8UC3);
      cv::randu(image, cv::Scalar::all(100), cv::Scalar::all(110));
    }
    r.frames.joints = head_.State();
    r.ok = true;
    return r;
  }
  std::atomic<bool> unplugged{false};  ///< (set from another thread in the controller's tests)

 private:
  const HeadActuator& head_;
};

}  // namespace saccade::stand_in
