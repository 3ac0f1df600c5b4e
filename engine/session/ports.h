#pragma once
// The interfaces that devices implement (docs/architecture.md, Rules, 2): the session talks to cameras and to
// the head only through these, so simulated, real and replayed devices are interchangeable.

#include <array>
#include <opencv2/core.hpp>
#include <string>

#include "engine/geometry/head_model.h"

namespace saccade {

/// Outcome of a head motion command.
struct HeadMoveResult {
  bool ok = false;
  std::string error;        ///< why the move was refused or failed (empty when ok)
  JointState reached{};     ///< joint state at the end of the move
  double duration_s = 0.0;  ///< how long the motion took (or will take, for a simulated head)
  /// The device failed or is gone (unplugged, no permission, no answer), as opposed to a command
  /// it refused (a target outside the limits): the session pauses and resumes when it is back.
  bool fault = false;
};

/// A head that can be driven to a joint state.
class HeadActuator {
 public:
  virtual ~HeadActuator() = default;
  /// The current joint state.
  virtual JointState State() const = 0;
  /// Joint limits (position and velocity) of this head.
  virtual const std::array<JointLimit, kNumJoints>& Limits() const = 0;
  /// Moves to `target`; a target outside the limits is refused with a message, not clamped.
  virtual HeadMoveResult MoveTo(const JointState& target) = 0;
};

/// Four synchronised images with the joint state at capture.
struct CameraFrames {
  std::array<cv::Mat, kNumCameras> images;  ///< BGR, indexed by CameraId
  JointState joints{};                      ///< joint state when the images were taken
  double timestamp_s = 0.0;                 ///< capture time (device clock)
  const cv::Mat& Image(CameraId id) const { return images[static_cast<size_t>(Index(id))]; }
};

/// Outcome of a frame request.
struct FrameResult {
  bool ok = false;
  std::string error;
  CameraFrames frames;
  /// When not ok: a device fault (the session pauses and tries again), unless the source can
  /// never give these frames (a replay that diverged from its recording: the session stops).
  bool fault = true;
};

/// A source of synchronised frames from the four cameras.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual FrameResult Grab() = 0;
};

/// What the session asks of the teacher: move the object the head is looking at.
struct TeacherRequest {
  int push = 0;                                      ///< 1 for the first move
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< world point the head looks at (the object)
  std::string prompt;                                ///< what a front end shows the teacher
};

/// The teacher's answer: the move is done, or it could not be made.
struct TeacherReply {
  bool ok = false;
  std::string error;  ///< why no move was made
  std::string note;   ///< what was done, for the log (e.g. the simulated teacher's shift)
};

/// A teacher who moves objects: a person at the robot (a front end waits for "I moved it"), the
/// simulated teacher, or a recorded session's moves. Returns when the move is finished.
class Teacher {
 public:
  virtual ~Teacher() = default;
  virtual TeacherReply Move(const TeacherRequest& request) = 0;
};

}  // namespace saccade
