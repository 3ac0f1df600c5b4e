#pragma once
// Replay of a recorded session (engine/session/recording.h) through the same ports as live
// devices: the cameras give the recorded frames in order, the head answers each move with what
// the recorded head reported, the teacher with the recorded moves. The session must ask for the
// same things in the same order; when it does not (other options, other code), the replay says
// where it diverged instead of feeding the session wrong data. The session's own inputs (which
// hypothesis, how many moves) are not device events: the replay skips them, and Inputs() gives
// them to the caller to set up the same session.

#include <memory>
#include <string>

#include "engine/session/recording.h"

namespace saccade {

class ReplayDevices {
 public:
  /// Reads the recording and decodes all its images up front (so that grabbing costs nothing,
  /// as a benchmark needs); throws std::runtime_error naming a missing or unreadable file.
  explicit ReplayDevices(const std::string& directory);
  ~ReplayDevices();
  ReplayDevices(const ReplayDevices&) = delete;
  ReplayDevices& operator=(const ReplayDevices&) = delete;

  FrameSource& cameras();
  HeadActuator& head();
  saccade::Teacher& teacher();

  const Recording& recording() const;
  /// The session's recorded inputs (the first "inputs" event), if any.
  const RecordedEvent* Inputs() const;
  /// Back to the start of the recording (the images stay decoded).
  void Rewind();
  /// Events replayed so far; every event was replayed when it equals recording().events.size().
  size_t position() const;

 private:
  struct Shared;
  std::unique_ptr<Shared> state_;
};

}  // namespace saccade
