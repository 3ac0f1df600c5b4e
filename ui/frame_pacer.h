#pragma once
// When the window draws a frame. A window that redraws at 60 frames a second while nothing
// changes keeps one core of the teacher's machine busy (llvmpipe: about half a core at 1280x800)
// and takes it from the engine's worker, which the teacher waits on. The window draws when
// something can have changed what it shows:
//   - input (keys, pointer, wheel, the window resized or exposed), and the few frames after it in
//     which Dear ImGui settles what the input changed (hovering, a tab's layout, a popup);
//   - a new state published by the controller (its generation);
//   - while a text field has the keyboard (the caret), at the full rate;
//   - while the engine works, at the busy spinner's rate;
//   - else once a second (the status file's frame statistics stay fresh).
// Pure logic over seconds, so that it is tested without a window.

#include <algorithm>
#include <cstdint>

namespace saccade::ui {

struct FramePacerOptions {
  double frame_s = 1.0 / 60;  ///< the fastest rate: input, settling, typing
  double busy_s = 1.0 / 8;    ///< while the engine works (the spinner turns at 8 steps a second)
  double idle_s = 1.0;        ///< otherwise
  int settle_frames = 3;      ///< frames drawn after input or a new state
};

/// What the loop saw since the last frame.
struct FrameCause {
  bool input = false;       ///< an input or window event arrived
  uint64_t generation = 0;  ///< the controller's state generation now
  bool busy = false;        ///< the engine is working
  bool typing = false;      ///< a text field has the keyboard
};

class FramePacer {
 public:
  explicit FramePacer(FramePacerOptions options = {}) : options_(options) {}

  /// Whether to draw a frame at time `now_s` (seconds, monotonic). Call at every wake-up; what
  /// `cause` reports is kept, so the caller clears its input flag after each call.
  bool Due(const FrameCause& cause, double now_s) {
    if (!drawn_ || cause.input || cause.generation != generation_) settle_ = options_.settle_frames;
    generation_ = cause.generation;
    if (!drawn_) return true;
    const double interval = settle_ > 0 || cause.typing ? options_.frame_s
                            : cause.busy                ? options_.busy_s
                                                        : options_.idle_s;
    return now_s - last_s_ >= interval;
  }

  /// A frame was drawn at `now_s`.
  void Drawn(double now_s) {
    drawn_ = true;
    last_s_ = now_s;
    settle_ = std::max(0, settle_ - 1);
  }

  /// How long the loop may wait for events before it checks again: until the next frame when
  /// one is pending at the full rate, and never longer than a frame, so that a state the worker
  /// publishes is drawn within a frame of it (a wake-up that draws nothing costs nothing).
  double WaitSeconds(double now_s) const {
    if (drawn_ && settle_ == 0) return options_.frame_s;
    return std::clamp(options_.frame_s - (now_s - last_s_), 0.001, options_.frame_s);
  }

 private:
  FramePacerOptions options_;
  bool drawn_ = false;
  double last_s_ = 0;
  uint64_t generation_ = 0;
  int settle_ = 0;
};

}  // namespace saccade::ui
