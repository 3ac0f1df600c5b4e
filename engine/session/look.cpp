#include "engine/session/look.h"

#include <cmath>
#include <sstream>

namespace saccade {

LookReport LookAt(const Head& head, HeadActuator& actuator, FrameSource& cameras, const Eigen::Vector3d& target,
                  const LookOptions& options) {
  LookReport report;
  report.target = target;
  report.before = actuator.State();
  report.gaze = SolveGaze(head, report.before, target, options.gaze);
  const bool usable = report.gaze.reachable || report.gaze.max_residual_px <= options.move_when_unreachable_within_px;
  if (!report.gaze.reachable) report.error = report.gaze.message;
  if (!usable) return report;
  report.move = actuator.MoveTo(report.gaze.joints);
  if (!report.move.ok) {
    report.device_fault = report.move.fault;
    report.error = (report.move.fault ? "the head failed during the saccade: " : "the head refused the saccade: ") +
                   report.move.error;
    return report;
  }
  report.moved = true;
  report.frames = cameras.Grab();
  if (!report.frames.ok) {
    report.device_fault = report.frames.fault;
    report.error = "no frames after the saccade: " + report.frames.error;
    return report;
  }
  report.ok = report.gaze.reachable;
  return report;
}

LookReport LookAtHypothesis(const Head& head, HeadActuator& actuator, FrameSource& cameras,
                            const HypothesisReport& hypotheses, int hypothesis_id, const LookOptions& options) {
  for (const Hypothesis& h : hypotheses.hypotheses) {
    if (h.id == hypothesis_id) return LookAt(head, actuator, cameras, h.centroid, options);
  }
  LookReport report;
  report.before = actuator.State();
  std::ostringstream why;
  why << "there is no hypothesis " << hypothesis_id << " (";
  if (hypotheses.hypotheses.empty()) why << "there are none";
  for (size_t i = 0; i < hypotheses.hypotheses.size(); ++i) why << (i ? ", " : "ids: ") << hypotheses.hypotheses[i].id;
  why << ")";
  report.error = why.str();
  return report;
}

}  // namespace saccade
