#pragma once
// One saccade of the teaching procedure (the paper's section IV): from the head's current posture,
// solve the gaze that centres a target in both foveal cameras, move the head there and grab the
// four images again. The target is a world point or a hypothesis's centroid (the paper's eq. 1).
// Works over the ports only, so the same code drives the simulated head and a real one.

#include <string>

#include "engine/geometry/gaze.h"
#include "engine/hypotheses/hypotheses.h"
#include "engine/session/ports.h"

namespace saccade {

struct LookOptions {
  GazeOptions gaze;
  /// When the target cannot be centred, still move to the best posture found if it brings the
  /// target within this many pixels of both foveal centres (inside the foveal images, so the
  /// object is seen there); otherwise stay. 0 never moves for an unreachable target.
  double move_when_unreachable_within_px = 200;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Group("gaze", o.gaze);
    v.Field("move_when_unreachable_within_px", o.move_when_unreachable_within_px,
            "pixels: an unreachable target this near both foveal centres is still looked at");
  }
};

struct LookReport {
  bool ok = false;                                   ///< the target was centred and the new frames were grabbed
  std::string error;                                 ///< why not (unreachable target, refused move, lost camera)
  bool device_fault = false;                         ///< the head failed (HeadMoveResult::fault) or the cameras did
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< world frame
  JointState before{};                               ///< posture before the saccade
  GazeSolution gaze;                                 ///< the solved posture and its residual
  bool moved = false;                                ///< the head was commanded (and reached gaze.joints)
  HeadMoveResult move;                               ///< duration of the saccade (by the head's velocity limits)
  FrameResult frames;                                ///< the four images after the saccade (when grabbed)
};

/// Saccade to a world point.
LookReport LookAt(const Head& head, HeadActuator& actuator, FrameSource& cameras, const Eigen::Vector3d& target,
                  const LookOptions& options = {});

/// Saccade to the centroid of the hypothesis with id `hypothesis_id`; a missing id is reported
/// in the error, naming the ids there are.
LookReport LookAtHypothesis(const Head& head, HeadActuator& actuator, FrameSource& cameras,
                            const HypothesisReport& hypotheses, int hypothesis_id, const LookOptions& options = {});

}  // namespace saccade
