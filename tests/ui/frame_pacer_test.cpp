// The window's frame pacing (ui/frame_pacer.h): it draws after input and new states, at the
// spinner's rate while the engine works, and once a second otherwise.
#include "ui/frame_pacer.h"

#include <gtest/gtest.h>

namespace saccade::ui {
namespace {

/// Frames drawn by a loop that wakes every `step_s` from `from_s` to `to_s`, each wake-up seeing
/// `cause`.
int FramesDrawn(FramePacer& pacer, const FrameCause& cause, double from_s, double to_s, double step_s = 0.001) {
  int frames = 0;
  for (double t = from_s; t < to_s; t += step_s) {
    if (pacer.Due(cause, t)) {
      pacer.Drawn(t);
      ++frames;
    }
  }
  return frames;
}

TEST(FramePacer, AWindowThatWaitsDrawsOnceASecond) {
  FramePacer pacer;
  EXPECT_TRUE(pacer.Due({}, 0.0)) << "the first frame is drawn at once";
  pacer.Drawn(0.0);
  // The first frame's two more while it settles, then one a second.
  EXPECT_EQ(FramesDrawn(pacer, {}, 0.001, 10.0), 2 + 9);
  EXPECT_DOUBLE_EQ(pacer.WaitSeconds(10.0), 1.0 / 60) << "it still looks for new states every frame";
}

TEST(FramePacer, InputAndNewStatesDrawAtOnceAndSettleForAFewFrames) {
  FramePacer pacer;
  pacer.Due({}, 0.0);
  pacer.Drawn(0.0);
  FramesDrawn(pacer, {}, 0.001, 5.0);
  FrameCause click;
  click.input = true;
  EXPECT_TRUE(pacer.Due(click, 5.5)) << "input is drawn at once";
  pacer.Drawn(5.5);
  // Three frames in all at the full rate, then the window waits again.
  EXPECT_EQ(FramesDrawn(pacer, {}, 5.501, 5.6), 2);
  EXPECT_EQ(FramesDrawn(pacer, {}, 5.6, 6.4), 0);

  FrameCause published;
  published.generation = 7;
  EXPECT_TRUE(pacer.Due(published, 7.2)) << "a new state is drawn at once";
  pacer.Drawn(7.2);
  EXPECT_EQ(FramesDrawn(pacer, published, 7.201, 8.0), 2) << "the same generation again is no new state";
}

TEST(FramePacer, TheEngineWorkingTurnsTheSpinnerAndTypingDrawsAtTheFullRate) {
  FramePacer pacer;
  pacer.Due({}, 0.0);
  pacer.Drawn(0.0);
  FramesDrawn(pacer, {}, 0.001, 2.0);
  FrameCause busy;
  busy.busy = true;
  EXPECT_EQ(FramesDrawn(pacer, busy, 2.0, 4.0), 16) << "8 frames a second";
  FrameCause typing;
  typing.typing = true;
  const int frames = FramesDrawn(pacer, typing, 4.0, 5.0);
  EXPECT_GE(frames, 58);
  EXPECT_LE(frames, 61);
}

TEST(FramePacer, ItWaitsUntilTheNextFrameOnlyWhenOneIsPending) {
  FramePacer pacer;
  pacer.Due({}, 0.0);
  pacer.Drawn(0.0);
  EXPECT_NEAR(pacer.WaitSeconds(0.010), 1.0 / 60 - 0.010, 1e-12) << "settling: the rest of the frame";
  EXPECT_DOUBLE_EQ(pacer.WaitSeconds(0.5), 0.001) << "a pending frame that is late: at once";
  FramesDrawn(pacer, {}, 0.001, 3.0);
  EXPECT_DOUBLE_EQ(pacer.WaitSeconds(3.0), 1.0 / 60) << "nothing pending: one frame's wait";
}

}  // namespace
}  // namespace saccade::ui
