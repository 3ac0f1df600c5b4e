#include "devices/sim/sim_head.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace saccade::sim {
namespace {

/// Time for a rest-to-rest move of `distance` under speed `v` and acceleration `a`.
double TrapezoidTime(double distance, double v, double a) {
  if (distance <= 0) return 0.0;
  if (distance >= v * v / a) return distance / v + v / a;
  return 2.0 * std::sqrt(distance / a);
}

/// Fraction of the distance covered at time t of a synchronised profile lasting T with peak
/// speed fraction chosen so that it ends at T (symmetric trapezoid with ramps of length r).
double ProfileFraction(double t, double total, double ramp) {
  if (total <= 0) return 1.0;
  t = std::clamp(t, 0.0, total);
  ramp = std::min(ramp, total / 2);
  const double cruise = total - 2 * ramp;
  const double vmax = 1.0 / (ramp + cruise);  // area under the profile is 1
  if (t < ramp) return 0.5 * vmax * t * t / ramp;
  if (t < ramp + cruise) return 0.5 * vmax * ramp + vmax * (t - ramp);
  const double rest = total - t;
  return 1.0 - 0.5 * vmax * rest * rest / ramp;
}

}  // namespace

void SimHeadOptions::Check() const {
  if (!(ramp_time > 0 && ramp_time < 5)) throw std::invalid_argument("sim head: ramp_time must be in (0, 5) s");
}

SimHead::SimHead(HeadModel model, const JointState& initial, SimHeadOptions options)
    : model_(std::move(model)), state_(initial), options_(options) {
  options_.Check();
  model_.CheckJointState(initial);
}

double SimHead::MoveDuration(const JointState& from, const JointState& to) const {
  double duration = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    const double v = model_.limits()[i].velocity;
    duration = std::max(duration, TrapezoidTime(std::abs(to[i] - from[i]), v, v / options_.ramp_time));
  }
  return duration;
}

JointState SimHead::StateDuringMove(const JointState& from, const JointState& to, double t) const {
  const double total = MoveDuration(from, to);
  const double f = ProfileFraction(t, total, std::min(options_.ramp_time, total / 2));
  JointState out;
  for (size_t i = 0; i < out.size(); ++i) out[i] = from[i] + f * (to[i] - from[i]);
  return out;
}

HeadMoveResult SimHead::MoveTo(const JointState& target) {
  HeadMoveResult result;
  result.reached = state_;
  if (std::string problem = model_.LimitViolation(target); !problem.empty()) {
    result.error = "move refused: " + problem;
    return result;
  }
  result.duration_s = MoveDuration(state_, target);
  state_ = target;
  result.reached = state_;
  result.ok = true;
  return result;
}

}  // namespace saccade::sim
