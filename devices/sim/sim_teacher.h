#pragma once
// The simulated teacher as the session's Teacher port: on each request it moves one object of
// the scene (the named one, or the one nearest the point the head looks at) by PlanTeacherMove,
// and updates the renderer, so that the next grab sees the object where it went.

#include <cstdint>
#include <string>

#include "devices/sim/renderer.h"
#include "devices/sim/teacher.h"
#include "engine/session/ports.h"

namespace saccade::sim {

class SimTeacher : public Teacher {
 public:
  /// `scene`, `renderer`, `head` and `actuator` must outlive the teacher. An empty `object` moves
  /// the object nearest the requested target. Move k uses the random stream of `seed + k`.
  SimTeacher(LoadedScene& scene, SceneRenderer& renderer, const Head& head, const HeadActuator& actuator,
             std::string object, uint64_t seed, TeacherOptions options = {});

  TeacherReply Move(const TeacherRequest& request) override;
  /// The object to move from now on (empty: the one nearest the target).
  void SetObject(std::string object) { object_ = std::move(object); }

  /// The moves made so far.
  const std::vector<TeacherMove>& Moves() const { return moves_; }

 private:
  /// Of `planned` and other moves of `name`, the one that keeps the object in view, and shows a
  /// half-hidden one in full (TeacherOptions::min_visible_kept, min_visible_shown).
  TeacherMove KeepInView(const TeacherMove& planned, const std::string& name, uint64_t stream,
                         const Eigen::Vector3d& viewer, const JointState& q);
  /// The object's pixels in the left peripheral image at posture `q`; alone: with the others away.
  int VisiblePixels(int object, const JointState& q);
  int VisiblePixelsAlone(int object, const JointState& q);

  LoadedScene& scene_;
  SceneRenderer& renderer_;
  const Head& head_;
  const HeadActuator& actuator_;
  std::string object_;
  uint64_t seed_;
  TeacherOptions options_;
  std::vector<TeacherMove> moves_;
};

/// The object of `scene` whose base centre is nearest `point` in the table plane (-1 if none).
int NearestObject(const LoadedScene& scene, const Eigen::Vector3d& point);

}  // namespace saccade::sim
