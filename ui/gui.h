#pragma once
// The teaching program's window (docs/architecture.md, Threads): GLFW + OpenGL 3.3 + Dear ImGui 1.86, fixed
// layout (no docking in 1.86): the four camera views (left), the procedure and the recognition
// (right), and tabs for the log, the object database, the head and the parameters (bottom).
//
// The UI thread owns the GL context and never waits for the engine: every frame it takes the
// controller's published state (one lock, a shared_ptr copy), uploads the images when they
// changed, draws, and sends commands, which return at once.

#include <functional>
#include <string>

#include "engine/session/controller.h"

namespace saccade::ui {

struct GuiOptions {
  int width = 1280, height = 800;
  std::string title = "Saccade";
  /// The session's parameters at start (the parameters tab edits them for the next session).
  LearningOptions session;
  /// Devices for a scene file (the head tab's "Open scene"); null: that control is hidden.
  std::function<DeviceFactory(const std::string& scene)> scene_devices;
  std::string scene;  ///< the scene file open at start (shown in the head tab)
  /// When set: a JSON of what the window shows (step, prompt, hypotheses and where they are on the
  /// screen, answers, database, frame times) rewritten whenever it changes, for scripts and tests.
  std::string status_file;
};

/// Opens the window and runs until it is closed (or Ctrl+Q). Returns the exit status: 0, or 1 when
/// no window could be opened (no display, no OpenGL 3.3), with the reason on stderr. On exit it
/// prints the frame times (median and 95th percentile, while the engine worked and while idle).
int RunGui(SessionController& controller, GuiOptions options);

}  // namespace saccade::ui
