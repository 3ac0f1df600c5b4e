#pragma once
// Gaze control (the paper's section IV): the joint state that brings a 3-D target to the centre
// of both foveal images, by the virtual mechanism approach (Omrcen & Ude, ICRA 2010).
//
// Each foveal camera's optical axis is extended by a virtual prismatic joint whose end is to reach
// the target. The two chains (neck, head tilt, common eye tilt, one eye pan, one virtual joint)
// share their first five joints; together they have 9 unknowns for 6 equations (both virtual end
// points at the target), so the problem is redundant. The redundancy goes to a natural posture:
// among the postures that fixate the target, the solver looks for the one nearest to the
// preferred posture (the neck and head where they were, so little neck motion; the eyes near the
// middle of their range) in a weighted metric. Each iteration is the damped least-squares step
// that solves the linearised task with the smallest weighted distance to the preferred posture
// (a Gauss-Newton step of the constrained problem). Joints that reach a limit are frozen and the
// step is taken again by the others, so no limit is ever exceeded.
//
// A target is reachable when the solved posture puts it within `reachable_px` of the principal
// point of both foveal cameras, in front of them; otherwise the best posture found is returned,
// marked unreachable, with the reason.

#include <array>
#include <string>

#include "engine/geometry/head_model.h"
#include "engine/util/option_fields.h"

namespace saccade {

struct GazeOptions {
  int max_iterations = 200;
  double damping = 1e-3;        ///< damped least squares lambda (the task is in metres)
  double tolerance_px = 0.01;   ///< stop when both foveal residuals are below this...
  double tolerance_rad = 1e-6;  ///< ...and the posture step is below this
  double reachable_px = 1.0;    ///< largest residual of a solution called reachable
  double min_distance = 0.05;   ///< metres: the target must lie this far in front of both foveal cameras
  double max_step = 0.2;        ///< radians: largest change of one joint per iteration
  /// Natural posture: the solution minimises sum_j weight_j * (q_j - preferred_j)^2 over the
  /// postures that fixate the target, with the neck joints and head tilt preferring where they
  /// start (moving the neck is expensive) and the eye joints preferring 0 (eyes near the middle
  /// of their range). Order of JointId; per radian squared.
  std::array<double, kNumJoints> posture_weight = {1, 1, 1, 1, 0.3, 0.3, 0.3};
  double virtual_weight = 0.01;  ///< per metre squared: the virtual joints' lengths are nearly free
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("max_iterations", o.max_iterations, Range::AtLeast(1), "iterations of the gaze solution");
    v.Field("damping", o.damping, Range::AtLeast(0), "damped least squares lambda (the task is in metres)");
    v.Field("tolerance_px", o.tolerance_px, Range::Above(0), "stop when both foveal residuals are below this");
    v.Field("tolerance_rad", o.tolerance_rad, Range::Above(0), "and the posture step is below this (radians)");
    v.Field("reachable_px", o.reachable_px, "largest residual of a solution called reachable");
    v.Field("min_distance", o.min_distance, Range::Above(0), "metres: a nearer target is refused");
    v.Field("max_step", o.max_step, Range::Above(0), "radians per iteration");
    v.Field("posture_weight", o.posture_weight, Range::Above(0), "per joint: the pull towards the natural posture");
    v.Field("virtual_weight", o.virtual_weight, Range::Above(0), "weight of the virtual joints, per metre squared");
  }
};

struct GazeSolution {
  JointState joints{};  ///< within the head's limits, always
  bool reachable = false;
  std::string message;                  ///< why not reachable (empty when reachable)
  std::array<double, 2> residual_px{};  ///< left, right foveal: target's distance to the principal point
  double max_residual_px = 0;
  std::array<double, 2> distance{};  ///< left, right: lengths of the virtual joints (metres)
  int iterations = 0;
  double ms = 0;
};

/// Solves for the posture that fixates `target_in_world` with both foveal cameras, starting at
/// `start` (the head's current joint state, which must be within the limits).
GazeSolution SolveGaze(const Head& head, const JointState& start, const Eigen::Vector3d& target_in_world,
                       const GazeOptions& options = {});

/// Distance (pixels) of a world point's image to the principal point of a camera at joint state
/// q; infinity when the point is not in front of the camera.
double FovealResidualPx(const Head& head, CameraId camera, const JointState& q, const Eigen::Vector3d& point_in_world);

}  // namespace saccade
