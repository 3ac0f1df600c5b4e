#include "devices/sim/sim_teacher.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>

namespace saccade::sim {

namespace {
constexpr double kAway = 100;  // metres: where the other objects go while one is rendered alone
}  // namespace

int NearestObject(const LoadedScene& scene, const Eigen::Vector3d& point) {
  int best = -1;
  double best_d = 0;
  for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
    const auto& o = scene.scene.objects[i];
    const double d = std::hypot(o.x - point.x(), o.y - point.y());
    if (best < 0 || d < best_d) {
      best = static_cast<int>(i);
      best_d = d;
    }
  }
  return best;
}

SimTeacher::SimTeacher(LoadedScene& scene, SceneRenderer& renderer, const Head& head, const HeadActuator& actuator,
                       std::string object, uint64_t seed, TeacherOptions options)
    : scene_(scene),
      renderer_(renderer),
      head_(head),
      actuator_(actuator),
      object_(std::move(object)),
      seed_(seed),
      options_(options) {
  options_.Check();
}

int SimTeacher::VisiblePixels(int object, const JointState& q) {
  return cv::countNonZero(renderer_.RenderIds(q, CameraId::kPeripheralLeft) == ObjectId(static_cast<size_t>(object)));
}

int SimTeacher::VisiblePixelsAlone(int object, const JointState& q) {
  const std::vector<SceneObject> objects = scene_.scene.objects;
  for (size_t j = 0; j < objects.size(); ++j)
    if (static_cast<int>(j) != object) scene_.scene.objects[j].x -= kAway;
  renderer_.UpdateObjectPoses(scene_);
  const int alone = VisiblePixels(object, q);
  scene_.scene.objects = objects;
  renderer_.UpdateObjectPoses(scene_);
  return alone;
}

TeacherMove SimTeacher::KeepInView(const TeacherMove& planned, const std::string& name, uint64_t stream,
                                   const Eigen::Vector3d& viewer, const JointState& q) {
  // The pixels of the object the left peripheral camera sees, before and after.
  const int before = VisiblePixels(planned.object, q);
  // Half hidden: fewer pixels than the shown fraction of those the camera would see of it with
  // the other objects out of the way.
  const double shown_target =
      options_.min_visible_shown > 0 ? options_.min_visible_shown * VisiblePixelsAlone(planned.object, q) : 0.0;
  const bool hidden = before < shown_target;
  TeacherMove best = planned;
  double best_score = -1;
  // Tries a move; true when it is good enough to make.
  auto consider = [&](const TeacherMove& m) {
    if (!m.ok) return false;
    ApplyTeacherMove(scene_, m);
    renderer_.UpdateObjectPoses(scene_);
    const int after = VisiblePixels(m.object, q);
    scene_.scene.objects[static_cast<size_t>(m.object)] = m.before;
    const double kept = before > 0 ? static_cast<double>(after) / before : 1.0;
    // Hidden in part: the move that shows most of it; else the one that hides least.
    const double score = hidden ? after : kept;
    if (score > best_score) {
      best = m;
      best_score = score;
    }
    return hidden ? after >= shown_target : kept >= options_.min_visible_kept;
  };
  const int n = options_.visibility_attempts;
  bool done = false;
  for (int attempt = 0; attempt < n && !done; ++attempt)
    done = consider(attempt == 0 ? planned
                                 : PlanTeacherMove(scene_, name, stream + 1000003ull * static_cast<uint64_t>(attempt),
                                                   viewer, options_));
  if (!hidden || options_.show_max_shift <= 0) return best;
  // No lateral move shows it: pulled out into view, in any direction, a little further each time.
  const double reach = std::max(options_.show_max_shift, options_.max_shift);
  for (int attempt = 0; attempt < n && !done; ++attempt) {
    TeacherOptions out = options_;
    out.lateral_cone = M_PI / 2;  // with either side of the lateral: every direction
    out.max_shift = options_.max_shift + (reach - options_.max_shift) * (attempt + 1) / n;
    done =
        consider(PlanTeacherMove(scene_, name, stream + 2000003ull * static_cast<uint64_t>(attempt + 1), viewer, out));
  }
  return best;
}

TeacherReply SimTeacher::Move(const TeacherRequest& request) {
  TeacherReply reply;
  std::string name = object_;
  if (name.empty()) {
    const int nearest = NearestObject(scene_, request.target);
    if (nearest < 0) {
      reply.error = "there is no object in the scene";
      return reply;
    }
    name = scene_.scene.objects[static_cast<size_t>(nearest)].name;
  }
  const JointState q = actuator_.State();
  const Eigen::Vector3d viewer = 0.5 * (head_.WorldFromCamera(CameraId::kPeripheralLeft, q).translation() +
                                        head_.WorldFromCamera(CameraId::kPeripheralRight, q).translation());
  const uint64_t stream = seed_ + static_cast<uint64_t>(std::max(0, request.push));
  TeacherMove move = PlanTeacherMove(scene_, name, stream, viewer, options_);
  if (!move.ok) {
    reply.error = move.error;
    return reply;
  }
  if (options_.min_visible_kept > 0 || options_.min_visible_shown > 0) move = KeepInView(move, name, stream, viewer, q);
  ApplyTeacherMove(scene_, move);
  renderer_.UpdateObjectPoses(scene_);
  moves_.push_back(move);
  char text[200];
  std::snprintf(text, sizeof(text), "moved '%s' by %.1f cm and %.1f deg", name.c_str(), 100 * move.Shift(),
                move.Rotation() * 180 / M_PI);
  reply.ok = true;
  reply.note = text;
  return reply;
}

}  // namespace saccade::sim
