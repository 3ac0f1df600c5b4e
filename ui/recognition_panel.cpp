#include "ui/recognition_panel.h"

#include <algorithm>

#include "ui/layout.h"

namespace saccade::ui {

std::string AnswerName(const ControllerState& state, const RecognitionAnswer& answer) {
  if (answer.object < 0) return answer.unknown ? "unknown" : "none";
  for (const ObjectInfo& o : state.objects)
    if (o.id == answer.object) return answer.unknown ? "unknown (nearest: " + o.name + ")" : o.name;
  return "object " + std::to_string(answer.object);
}

void RecognitionPanel::Draw(PanelContext& c) {
  PlaceWindow(Region::kRecognition);
  ImGui::Begin("Recognition", nullptr, kFixedWindow);
  const LearningSnapshot* snap = c.state.snapshot.get();
  bool any = false;
  if (snap) {
    for (int r = 0; r < kNumRepresentations; ++r) {
      const auto& answer = snap->recognition[static_cast<size_t>(r)];
      if (!answer) continue;
      any = true;
      ImGui::Text("%-12s", RepresentationName(static_cast<Representation>(r)));
      ImGui::SameLine();
      const bool known = answer->object >= 0 && !answer->unknown;
      ImGui::PushStyleColor(ImGuiCol_Text, known ? IM_COL32(120, 255, 120, 255) : IM_COL32(255, 180, 80, 255));
      ImGui::Text("%s", AnswerName(c.state, *answer).c_str());
      ImGui::PopStyleColor();
      ImGui::SameLine();
      ImGui::TextDisabled("(distance %.3f)", answer->distance);
      const size_t shown = std::min<size_t>(answer->nearest.size(), 3);
      for (size_t k = 0; k < shown; ++k) {
        const ObjectMatch& m = answer->nearest[k];
        std::string name = "object " + std::to_string(m.object);
        for (const ObjectInfo& o : c.state.objects)
          if (o.id == m.object) name = o.name;
        char label[128];
        std::snprintf(label, sizeof label, "%s  %.3f", name.c_str(), m.distance);
        ImGui::Indent();
        ImGui::ProgressBar(static_cast<float>(std::clamp(m.distance, 0.0, 1.0)), {-1, 0}, label);
        ImGui::Unindent();
      }
    }
  }
  if (!any) {
    if (c.state.objects.empty())
      ImGui::TextWrapped(
          "The database holds no objects yet: learn one, name it and save it; later sessions recognise it.");
    else
      ImGui::TextWrapped("Recognition answers appear after the saccade and after every move.");
  }
  ImGui::End();
}

}  // namespace saccade::ui
