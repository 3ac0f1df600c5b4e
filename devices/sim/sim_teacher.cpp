#include "devices/sim/sim_teacher.h"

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
  if (options_.min_visible_kept > 0 || options_.min_visible_shown > 0) {
    // Keep the object in view: the pixels of it the left peripheral camera sees, before and after.
    const uint16_t id = ObjectId(static_cast<size_t>(move.object));
    auto visible = [&]() { return cv::countNonZero(renderer_.RenderIds(q, CameraId::kPeripheralLeft) == id); };
    const int before = visible();
    // Half hidden: fewer pixels than the shown fraction of those the camera would see of it with
    // the other objects out of the way.
    double shown_target = 0;
    if (options_.min_visible_shown > 0) {
      const std::vector<SceneObject> objects = scene_.scene.objects;
      for (size_t j = 0; j < objects.size(); ++j)
        if (static_cast<int>(j) != move.object) scene_.scene.objects[j].x -= kAway;
      renderer_.UpdateObjectPoses(scene_);
      shown_target = options_.min_visible_shown * visible();
      scene_.scene.objects = objects;
      renderer_.UpdateObjectPoses(scene_);
    }
    const bool hidden = before < shown_target;
    TeacherMove best = move;
    double best_score = -1;
    for (int attempt = 0; attempt < options_.visibility_attempts; ++attempt) {
      TeacherMove m = attempt == 0 ? move
                                   : PlanTeacherMove(scene_, name, stream + 1000003ull * static_cast<uint64_t>(attempt),
                                                     viewer, options_);
      if (!m.ok) continue;
      ApplyTeacherMove(scene_, m);
      renderer_.UpdateObjectPoses(scene_);
      const int after = visible();
      scene_.scene.objects[static_cast<size_t>(m.object)] = m.before;
      const double kept = before > 0 ? static_cast<double>(after) / before : 1.0;
      // Hidden in part: the move that shows most of it; else the one that hides least.
      const double score = hidden ? after : kept;
      if (score > best_score) {
        best = m;
        best_score = score;
      }
      if (hidden ? after >= shown_target : kept >= options_.min_visible_kept) break;
    }
    move = best;
  }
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
