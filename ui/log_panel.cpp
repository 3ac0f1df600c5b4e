#include "ui/log_panel.h"

namespace saccade::ui {

void LogPanel::Draw(PanelContext& c) {
  ImGui::BeginChild("##log", {0, 0}, false, ImGuiWindowFlags_HorizontalScrollbar);
  for (const std::string& line : c.state.log) {
    const bool error = line.rfind("error", 0) == 0;
    if (error) ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 110, 110, 255));
    ImGui::TextUnformatted(line.c_str());
    if (error) ImGui::PopStyleColor();
  }
  if (c.state.log.size() != shown_ && ImGui::GetScrollY() >= ImGui::GetScrollMaxY() - 20) ImGui::SetScrollHereY(1.0f);
  shown_ = c.state.log.size();
  ImGui::EndChild();
}

}  // namespace saccade::ui
