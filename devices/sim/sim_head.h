#pragma once
// The simulated head: obeys joint limits and velocity limits (from the URDF) and an acceleration
// limit, so that a saccade takes time as on a real head. All joints start and stop together
// (synchronised trapezoidal profiles); the move's duration is that of the slowest joint.

#include "engine/geometry/head_model.h"
#include "engine/session/ports.h"

namespace saccade::sim {

struct SimHeadOptions {
  /// Time to reach full speed from rest, seconds (acceleration = velocity limit / this).
  double ramp_time = 0.15;
  void Check() const;
};

class SimHead : public HeadActuator {
 public:
  SimHead(HeadModel model, const JointState& initial, SimHeadOptions options = {});

  JointState State() const override { return state_; }
  const std::array<JointLimit, kNumJoints>& Limits() const override { return model_.limits(); }
  HeadMoveResult MoveTo(const JointState& target) override;

  /// Duration of a move from `from` to `to`, seconds.
  double MoveDuration(const JointState& from, const JointState& to) const;
  /// Joint state `t` seconds into a move from `from` to `to` (for animating a saccade).
  JointState StateDuringMove(const JointState& from, const JointState& to, double t) const;

 private:
  HeadModel model_;
  JointState state_;
  SimHeadOptions options_;
};

}  // namespace saccade::sim
