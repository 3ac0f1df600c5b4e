#include "ui/head_panel.h"

#include <imgui_stdlib.h>

#include <cmath>

namespace saccade::ui {

void HeadPanel::Draw(PanelContext& c) {
  const ControllerState& st = c.state;
  ImGui::BeginGroup();
  // Wrapped short of the joints' table beside it (a scene's path is long).
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + 540);
  ImGui::Text("devices: %s", st.devices_ready ? st.devices.c_str() : "not open");
  ImGui::PopTextWrapPos();
  if (c.shared.options->scene_devices) {
    ImGui::SetNextItemWidth(360);
    ImGui::InputText("##scene", &c.shared.scene);
    Mark(c.shared, "scene_path");
    ImGui::SameLine();
    ImGui::BeginDisabled(!c.Idle() || c.shared.scene.empty());
    const bool open = ImGui::Button("Open scene");
    Mark(c.shared, "open_scene");
    if (open) {
      c.shared.selected_hypothesis = -1;
      c.controller.OpenDevices(c.shared.options->scene_devices(c.shared.scene), c.shared.parameters);
    }
    ImGui::EndDisabled();
    // The arrangement as the teacher's moves left it, as a scene file to open again.
    ImGui::SetNextItemWidth(360);
    ImGui::InputTextWithHint("##saved_scene", "scene file to save the arrangement to", &c.shared.saved_scene);
    Mark(c.shared, "saved_scene_path");
    ImGui::SameLine();
    ImGui::BeginDisabled(!c.Idle() || !st.devices_ready || c.shared.saved_scene.empty());
    const bool save = ImGui::Button("Save scene");
    Mark(c.shared, "save_scene");
    if (save) c.controller.SaveScene(c.shared.saved_scene);
    ImGui::EndDisabled();
  }
  ImGui::EndGroup();
  ImGui::SameLine(560);
  ImGui::BeginGroup();
  const auto& names = JointNames();
  if (ImGui::BeginTable("joints", 3, ImGuiTableFlags_SizingFixedFit)) {
    for (int j = 0; j < kNumJoints; ++j) {
      const JointLimit& lim = st.limits[static_cast<size_t>(j)];
      const double q = st.joints[static_cast<size_t>(j)];
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(names[static_cast<size_t>(j)].c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%7.2f deg", q * 180 / M_PI);
      ImGui::TableNextColumn();
      const double span = lim.upper - lim.lower;
      const float fraction = span > 0 ? static_cast<float>((q - lim.lower) / span) : 0.5f;
      char label[64];
      std::snprintf(label, sizeof label, "%.0f .. %.0f deg", lim.lower * 180 / M_PI, lim.upper * 180 / M_PI);
      ImGui::ProgressBar(fraction, {300, ImGui::GetTextLineHeight()}, label);
    }
    ImGui::EndTable();
  }
  ImGui::EndGroup();
}

}  // namespace saccade::ui
