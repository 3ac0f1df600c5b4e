#pragma once
// What every panel gets each frame: the published state (read only), the controller (to send
// commands), and what the panels share on the UI thread (textures, the selection, the parameters
// being edited, where things are on the screen).

#include <imgui.h>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/session/controller.h"
#include "ui/gui.h"
#include "ui/texture.h"

namespace saccade::ui {

/// A hypothesis as the camera views panel placed it on the screen (for the status file).
struct PlacedHypothesis {
  int id = -1;
  ImVec2 screen{0, 0};  ///< its points' image centroid, in window pixels
  int points = 0;
  Eigen::Vector3d world = Eigen::Vector3d::Zero();  ///< its centroid
};

/// How the table view (table_panel.h) mapped the table this frame: world (x, y) is at window
/// pixel (left + (y_left - y) * scale, top + (x_top - x) * scale).
/// The head's forward (x) is up, its left (y) is left.
struct TableViewPlacement {
  bool shown = false;
  float left = 0, top = 0, scale = 1;  ///< window pixels, pixels per metre
  double x_top = 0, y_left = 0;        ///< metres: the world at the view's top-left corner
  ImVec2 ToScreen(double x, double y) const {
    return {left + static_cast<float>((y_left - y) * scale), top + static_cast<float>((x_top - x) * scale)};
  }
  Eigen::Vector2d ToWorld(const ImVec2& p) const {
    return {x_top - (p.y - top) / scale, y_left - (p.x - left) / scale};
  }
};

struct UiShared {
  const GuiOptions* options = nullptr;
  std::array<Texture, kNumCameras> views;      ///< the four camera images
  const LearningSnapshot* uploaded = nullptr;  ///< the snapshot whose images the textures hold
  int selected_hypothesis = -1;                ///< clicked in a view or in the list
  std::vector<PlacedHypothesis> placed;        ///< this frame's hypotheses on the screen
  LearningOptions parameters;                  ///< for the next session (the parameters tab)
  std::string parameters_error;                ///< why the edited parameters were not applied
  std::string name;                            ///< the object's name being typed
  std::string scene;                           ///< the scene path typed in the head tab
  std::string saved_scene;                     ///< where the head tab saves the arrangement
  std::string database;                        ///< the database path typed in the database tab
  TableViewPlacement table_view;               ///< this frame's table view, if it was drawn
  std::string dragged;                         ///< the object a hand drags in it ("" when none)
  bool keys_enabled = true;                    ///< false while a text field has the keyboard
  bool tall_bottom = false;                    ///< the bottom tabs take the lower half of the window (layout.h)
  /// Where this frame drew the controls that scripts click (their centres, window pixels).
  std::map<std::string, ImVec2> widgets;
  std::map<std::string, std::array<float, 4>> rects;  ///< the same controls' rectangles (x0, y0, x1, y1)
  bool quit = false;
};

struct PanelContext {
  const ControllerState& state;
  SessionController& controller;
  UiShared& shared;
  /// A command may be sent now: the worker is idle.
  bool Idle() const { return !state.busy; }
};

/// Records the last item's centre under `name` in UiShared::widgets (for the status file).
void Mark(UiShared& shared, const char* name);
/// The same for a labelled field: a point near its left end (the text, not the label or the -/+).
void MarkField(UiShared& shared, const char* name);

/// A key pressed since the last frame, without Ctrl, Alt or Super, while no text field has the
/// keyboard: a GLFW key code, which is the ASCII code for letters ('N') and the space, or one of
/// ImGui's named keys through ImGui::GetKeyIndex (the GLFW backend maps them to GLFW codes).
bool KeyPressed(const PanelContext& c, int key);
bool CtrlKeyPressed(int key);
/// A key pressed since the last frame, whoever has the keyboard (Enter in a text field).
bool TypedKey(int key);  ///< with Ctrl held (whoever has the keyboard)

}  // namespace saccade::ui
