#include "ui/parameters_panel.h"

#include <exception>
#include <vector>

namespace saccade::ui {
namespace {

/// The widgets of an options struct, from its list of fields (engine/util/option_fields.h): a
/// widget per field, named by it, its meaning as the tooltip; a tree node per group.
struct Editor {
  static void Edit(const char* name, bool& v) { ImGui::Checkbox(name, &v); }
  static void Edit(const char* name, int& v) { ImGui::InputInt(name, &v); }
  static void Edit(const char* name, double& v) { ImGui::InputDouble(name, &v, 0, 0, "%.6g"); }
  static void Edit(const char* name, float& v) { ImGui::InputFloat(name, &v, 0, 0, "%.6g"); }
  static void Edit(const char* name, uint64_t& v) { ImGui::InputScalar(name, ImGuiDataType_U64, &v); }
  static void Edit(const char* name, Eigen::Vector3d& v) {
    ImGui::InputScalarN(name, ImGuiDataType_Double, v.data(), 3, nullptr, nullptr, "%.4g");
  }
  template <size_t N>
  static void Edit(const char* name, std::array<double, N>& v) {
    ImGui::InputScalarN(name, ImGuiDataType_Double, v.data(), static_cast<int>(N), nullptr, nullptr, "%.3g");
  }
  /// The motion strategies: each of the default list's, tried or not, in the default order.
  static void Edit(const char* name, std::vector<MotionSource>& v) {
    ImGui::TextUnformatted(name);
    for (MotionSource m : DefaultMotionStrategies()) {
      bool tried = Tries(v, m);
      ImGui::SameLine();
      if (!ImGui::Checkbox(MotionSourceName(m), &tried)) continue;
      std::vector<MotionSource> next;
      for (MotionSource d : DefaultMotionStrategies())
        if (d == m ? tried : Tries(v, d)) next.push_back(d);
      v = std::move(next);
    }
  }
  template <class T>
  void Field(const char* name, T& v, const char* meaning) {
    Edit(name, v);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", meaning);
  }
  template <class T>
  void Field(const char* name, T& v, Range r, const char* meaning) {
    Edit(name, v);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s (%s)", meaning, r.Describe().c_str());
  }
  template <class T>
  void Group(const char* name, T& group) {
    if (!ImGui::TreeNode(name)) return;
    T::Fields(group, *this);
    ImGui::TreePop();
  }
  template <class T>
  void Input(const char*, T&) {}
};

/// Every option of a session, struct by struct.
void EditAll(LearningOptions& o) {
  Editor e;
  LearningOptions::Fields(o, e);
}

}  // namespace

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
  bool by_change = Tries(o.motion_strategies, MotionSource::kChange);
  if (ImGui::Checkbox("follow an untracked move by the change", &by_change))
    o.motion_strategies = by_change ? DefaultMotionStrategies() : Without(o.motion_strategies, MotionSource::kChange);
  ImGui::Checkbox("segment plain objects", &o.segment_plain);
  ImGui::Checkbox("segment every view", &o.segment_every_view);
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
  ImGui::Checkbox("near the peripheral hypothesis", &o.recognise_near_hypothesis);
  ImGui::InputDouble("radius (m)", &o.recognition_radius, 0.005, 0.02, "%.3f");
  ImGui::InputDouble("fixation radius (m)", &o.recognition_fixation_radius, 0.01, 0.05, "%.3f");
  ImGui::InputDouble("fixation height (m)", &o.recognition_fixation_height, 0.01, 0.05, "%.3f");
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
  ImGui::BeginChild("##every", {0, 0}, false);
  ImGui::PushItemWidth(160);
  if (ImGui::TreeNode("every option")) {
    EditAll(o);
    ImGui::TreePop();
  }
  ImGui::PopItemWidth();
  ImGui::EndChild();
}

}  // namespace saccade::ui
