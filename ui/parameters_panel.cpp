#include "ui/parameters_panel.h"

#include <exception>

namespace saccade::ui {

void ParametersPanel::Draw(PanelContext& c) {
  if (!initialised_) edit_ = c.shared.parameters, initialised_ = true;
  LearningOptions& o = edit_;
  ImGui::Columns(3, "parameters", false);
  ImGui::PushItemWidth(140);
  ImGui::TextDisabled("session");
  ImGui::InputInt("teacher moves", &o.pushes);
  MarkField(c.shared, "pushes");
  ImGui::Checkbox("foveal RBMF", &o.foveal_rbmf);
  ImGui::SameLine();
  ImGui::Checkbox("foveal SFF", &o.foveal_sff);
  ImGui::Checkbox("follow an untracked move by the change", &o.find_lost_by_change);
  ImGui::InputInt("min tracked features", &o.min_tracked_features);
  ImGui::NextColumn();
  ImGui::TextDisabled("validation");
  ImGui::InputDouble("SFF epsilon (m)", &o.validation.sff_epsilon, 0.001, 0.01, "%.4f");
  ImGui::InputDouble("max motion (m)", &o.validation.max_motion, 0.01, 0.05, "%.3f");
  ImGui::InputInt("min confirmed", &o.validation.min_confirmed);
  ImGui::InputInt("RBMF RANSAC trials", &o.validation.rigid.ransac.max_trials);
  ImGui::InputDouble("RBMF inlier threshold (m)", &o.validation.rigid.ransac.inlier_threshold, 0.001, 0.01, "%.4f");
  ImGui::NextColumn();
  ImGui::TextDisabled("recognition of the initial hypothesis");
  ImGui::InputDouble("radius (m)", &o.recognition_radius, 0.005, 0.02, "%.3f");
  ImGui::InputDouble("fixation radius (m)", &o.recognition_fixation_radius, 0.01, 0.05, "%.3f");
  ImGui::PopItemWidth();
  ImGui::Columns(1);
  const bool apply = ImGui::Button("Apply to the next session");
  Mark(c.shared, "apply_parameters");
  if (apply) {
    try {
      o.Check();
      c.shared.parameters = o;
      c.shared.parameters_error.clear();
    } catch (const std::exception& e) {
      c.shared.parameters_error = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Defaults")) {
    o = LearningOptions{};
  }
  ImGui::SameLine();
  if (ImGui::Button("Undo edits")) o = c.shared.parameters;
  if (!c.shared.parameters_error.empty()) {
    ImGui::SameLine();
    ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 110, 110, 255));
    ImGui::TextWrapped("not applied: %s", c.shared.parameters_error.c_str());
    ImGui::PopStyleColor();
  }
}

}  // namespace saccade::ui
