#include "devices/camera/replay.h"

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace saccade {

namespace {
constexpr double kPostureTolerance = 1e-5;  ///< radians

std::string Radians(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.7f", v);
  return text;
}
}  // namespace

struct ReplayDevices::Shared {
  Recording recording;
  std::vector<std::array<cv::Mat, kNumCameras>> images;  // per event (grabs only)
  size_t next = 0;
  JointState joints{};

  /// The next event, which must be of `kind`; otherwise an error naming where the replay diverged.
  const RecordedEvent* Next(RecordedEvent::Kind kind, std::string* error) {
    while (next < recording.events.size() && recording.events[next].kind == RecordedEvent::Kind::kInputs) ++next;
    if (next >= recording.events.size()) {
      *error = recording.directory + ": the recording ends here (the session asked for a " +
               std::string(EventName(kind)) + " after " + std::to_string(recording.events.size()) + " events)";
      return nullptr;
    }
    const RecordedEvent& e = recording.events[next];
    if (e.kind != kind) {
      *error = recording.directory + "/events.jsonl:" + std::to_string(e.line) +
               ": the replay diverged: the session asked for a " + EventName(kind) + ", the recording has a " +
               EventName(e.kind);
      return nullptr;
    }
    ++next;
    return &e;
  }

  struct Cameras : FrameSource {
    Shared* s;
    FrameResult Grab() override {
      FrameResult r;
      const RecordedEvent* e = s->Next(RecordedEvent::Kind::kGrab, &r.error);
      if (!e) {
        r.fault = false;  // the recording cannot give what was asked: no use trying again
        return r;
      }
      const size_t index = static_cast<size_t>(e - s->recording.events.data());
      r.ok = e->ok;
      r.error = e->error;
      if (e->ok) {
        r.frames.images = s->images[index];
        r.frames.joints = e->joints;
        r.frames.timestamp_s = e->timestamp_s;
      }
      return r;
    }
  } cameras;

  struct Head : HeadActuator {
    Shared* s;
    JointState State() const override { return s->joints; }
    const std::array<JointLimit, kNumJoints>& Limits() const override { return s->recording.header.limits; }
    HeadMoveResult MoveTo(const JointState& target) override {
      HeadMoveResult r;
      const RecordedEvent* e = s->Next(RecordedEvent::Kind::kMove, &r.error);
      if (!e) return r;
      for (size_t i = 0; i < kNumJoints; ++i) {
        // (1e-5 rad, 10 micrometres at a metre: what another build's rounding may change)
        if (std::abs(target[i] - e->target[i]) > kPostureTolerance) {
          r.error = s->recording.directory + "/events.jsonl:" + std::to_string(e->line) +
                    ": the replay diverged: the session commanded another posture than the recorded one (joint " +
                    JointNames()[i] + ": " + Radians(target[i]) + " instead of " + Radians(e->target[i]) + ")";
          return r;
        }
      }
      r = e->move;
      if (r.ok || r.fault) s->joints = r.reached;  // (a faulty move may have stopped half way)
      return r;
    }
  } head;

  struct Teach : saccade::Teacher {
    Shared* s;
    TeacherReply Move(const TeacherRequest& request) override {
      TeacherReply r;
      const RecordedEvent* e = s->Next(RecordedEvent::Kind::kTeacher, &r.error);
      if (!e) return r;
      if (e->push != request.push) {
        r.error = s->recording.directory + "/events.jsonl:" + std::to_string(e->line) +
                  ": the replay diverged: the session asked for move " + std::to_string(request.push) +
                  ", the recording has move " + std::to_string(e->push);
        return r;
      }
      r.ok = e->ok;
      r.error = e->error;
      r.note = e->note;
      return r;
    }
  } teacher;
};

ReplayDevices::ReplayDevices(const std::string& directory) : state_(std::make_unique<Shared>()) {
  state_->recording = ReadRecording(directory);
  state_->joints = state_->recording.header.initial;
  state_->images.resize(state_->recording.events.size());
  for (size_t k = 0; k < state_->recording.events.size(); ++k) {
    const RecordedEvent& e = state_->recording.events[k];
    if (e.kind != RecordedEvent::Kind::kGrab || !e.ok) continue;
    for (size_t c = 0; c < kNumCameras; ++c) {
      cv::Mat image = cv::imread(e.images[c], cv::IMREAD_COLOR);
      if (image.empty())
        throw std::runtime_error(e.images[c] + ": missing or not an image (recorded grab, line " +
                                 std::to_string(e.line) + ")");
      state_->images[k][c] = std::move(image);
    }
  }
  state_->cameras.s = state_->head.s = state_->teacher.s = state_.get();
}

ReplayDevices::~ReplayDevices() = default;

FrameSource& ReplayDevices::cameras() { return state_->cameras; }
HeadActuator& ReplayDevices::head() { return state_->head; }
Teacher& ReplayDevices::teacher() { return state_->teacher; }
const Recording& ReplayDevices::recording() const { return state_->recording; }
size_t ReplayDevices::position() const { return state_->next; }
void ReplayDevices::Rewind() {
  state_->next = 0;
  state_->joints = state_->recording.header.initial;
}
const RecordedEvent* ReplayDevices::Inputs() const {
  for (const auto& e : state_->recording.events)
    if (e.kind == RecordedEvent::Kind::kInputs) return &e;
  return nullptr;
}

}  // namespace saccade
