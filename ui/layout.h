#pragma once
// The window's fixed layout (ImGui 1.86 has no docking): regions as fractions of the display.

#include <imgui.h>

namespace saccade::ui {

enum class Region { kCameras, kProcedure, kRecognition, kBottom };
constexpr ImGuiWindowFlags kFixedWindow = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                          ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings |
                                          ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoBringToFrontOnFocus;

// (NoBringToFrontOnFocus: the windows stay in the order they are drawn, so the bottom one, drawn
// last, stays over the camera views when it is tall, whichever window was clicked.)

/// SetNextWindowPos/Size for the region (every frame: the layout follows the window's size).
/// `tall`: the bottom region takes the lower 58 % of the window (the database browser, the 3-D
/// view); the camera views and the procedure share the rest, and the recognition is not shown.
inline void PlaceWindow(Region region, bool tall = false) {
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  const float left = 0.615f * d.x, top = (tall ? 0.42f : 0.765f) * d.y, procedure = tall ? top : 0.52f * d.y;
  ImVec2 pos{0, 0}, size{0, 0};
  switch (region) {
    case Region::kCameras:
      pos = {0, 0}, size = {left, top};
      break;
    case Region::kProcedure:
      pos = {left, 0}, size = {d.x - left, procedure};
      break;
    case Region::kRecognition:
      pos = {left, procedure}, size = {d.x - left, top - procedure};
      break;
    case Region::kBottom:
      pos = {0, top}, size = {d.x, d.y - top};
      break;
  }
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
}

}  // namespace saccade::ui
