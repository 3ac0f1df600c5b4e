#pragma once
// Recording of a session through its ports, so that any session, real or simulated, can be re-run
// headlessly (docs/architecture.md, Ports): the recording devices wrap the real ones and write every
// grab (the four images as lossless PNG, the joint state, the time), every head move (the target
// and what the head reported) and every teacher move to a folder:
//
//   DIR/session.json     format, version, the head's initial joint state and joint limits
//   DIR/events.jsonl     one event per line: {"event": "grab" | "move" | "teacher", ...}
//   DIR/frames/NNNNNN_<camera>.png
//
// ReadRecording() reads it back (for the replay devices in devices/camera), refusing a damaged
// or foreign folder with a message that names the file, the line and the problem.

#include <array>
#include <fstream>
#include <string>
#include <vector>

#include "engine/session/ports.h"

namespace saccade {

/// What a replay needs besides the events: the head's state and where it stood.
struct RecordingHeader {
  JointState initial{};
  std::array<JointLimit, kNumJoints> limits{};
  std::string head_directory;                           ///< the head description used (URDF + calibration)
  Isometry3d world_from_base = Isometry3d::Identity();  ///< where the head's root link stood
};

/// Writes a recording folder. The folder is created; an existing recording in it is refused
/// (a recording is never overwritten).
class SessionRecorder {
 public:
  SessionRecorder(const std::string& directory, const RecordingHeader& header);
  void Grab(const FrameResult& result);
  void Move(const JointState& target, const HeadMoveResult& result);
  void Teach(const TeacherRequest& request, const TeacherReply& reply);
  /// The session's own inputs that a replay must repeat: the hypothesis chosen (by a click, or by
  /// the simulator's teacher pointing at an object), the number of moves and the foveal filters.
  void Inputs(int hypothesis, int pushes, bool rbmf, bool sff);

 private:
  void Write(const std::string& line);
  std::string directory_;
  std::ofstream events_;
  int grabs_ = 0;
};

/// Device wrappers that record what passes through them.
class RecordingFrameSource : public FrameSource {
 public:
  RecordingFrameSource(FrameSource& inner, SessionRecorder& recorder) : inner_(inner), recorder_(recorder) {}
  FrameResult Grab() override;

 private:
  FrameSource& inner_;
  SessionRecorder& recorder_;
};

class RecordingHead : public HeadActuator {
 public:
  RecordingHead(HeadActuator& inner, SessionRecorder& recorder) : inner_(inner), recorder_(recorder) {}
  JointState State() const override { return inner_.State(); }
  const std::array<JointLimit, kNumJoints>& Limits() const override { return inner_.Limits(); }
  HeadMoveResult MoveTo(const JointState& target) override;

 private:
  HeadActuator& inner_;
  SessionRecorder& recorder_;
};

class RecordingTeacher : public Teacher {
 public:
  RecordingTeacher(Teacher& inner, SessionRecorder& recorder) : inner_(inner), recorder_(recorder) {}
  TeacherReply Move(const TeacherRequest& request) override;

 private:
  Teacher& inner_;
  SessionRecorder& recorder_;
};

/// A session's three ports, recorded into one folder: the recorder and its wrappers together.
class RecordedDevices {
 public:
  RecordedDevices(const std::string& directory, const RecordingHeader& header, FrameSource& cameras, HeadActuator& head,
                  Teacher& teacher)
      : recorder_(directory, header),
        cameras_(cameras, recorder_),
        head_(head, recorder_),
        teacher_(teacher, recorder_) {}
  FrameSource& cameras() { return cameras_; }
  HeadActuator& head() { return head_; }
  Teacher& teacher() { return teacher_; }
  SessionRecorder& recorder() { return recorder_; }

 private:
  SessionRecorder recorder_;
  RecordingFrameSource cameras_;
  RecordingHead head_;
  RecordingTeacher teacher_;
};

/// One recorded event.
struct RecordedEvent {
  enum class Kind { kGrab, kMove, kTeacher, kInputs };
  Kind kind = Kind::kGrab;
  int line = 0;  ///< in events.jsonl, for messages
  bool ok = false;
  std::string error;
  // kGrab
  std::array<std::string, kNumCameras> images;  ///< paths of the PNGs, indexed by CameraId
  JointState joints{};
  double timestamp_s = 0;
  // kMove
  JointState target{};
  HeadMoveResult move;
  // kTeacher
  int push = 0;
  std::string note;
  // kInputs
  int hypothesis = -1, pushes = 0;
  bool rbmf = true, sff = true;
};

struct Recording {
  std::string directory;
  RecordingHeader header;
  std::vector<RecordedEvent> events;
};

/// Reads a recording folder; throws std::runtime_error naming the file and the problem.
Recording ReadRecording(const std::string& directory);

const char* EventName(RecordedEvent::Kind kind);  ///< "grab", "move", "teacher", "inputs"

}  // namespace saccade
