#include "ui/database_panel.h"

#include <imgui_stdlib.h>

#include <algorithm>

namespace saccade::ui {

void HueHistogram(const std::vector<float>& hue, ImVec2 size) {
  ImGui::Dummy(size);
  if (hue.empty()) return;
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(a, b, IM_COL32(30, 30, 36, 255));
  float top = 0;
  for (float h : hue) top = std::max(top, h);
  if (top <= 0) return;
  const float w = (b.x - a.x) / static_cast<float>(hue.size());
  for (size_t i = 0; i < hue.size(); ++i) {
    // Bin i covers hues [i, i + 1) / n of the circle: drawn in its own hue.
    const ImU32 colour = ImColor::HSV((static_cast<float>(i) + 0.5f) / static_cast<float>(hue.size()), 0.85f, 0.95f);
    const float x = a.x + w * static_cast<float>(i);
    draw->AddRectFilled({x + 0.5f, b.y - (b.y - a.y) * hue[i] / top}, {x + w - 0.5f, b.y}, colour);
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("saturation-weighted hue histogram, %zu bins", hue.size());
}

void DatabasePanel::Draw(PanelContext& c) {
  const ControllerState& st = c.state;
  ImGui::SetNextItemWidth(420);
  ImGui::InputText("##database", &c.shared.database);
  Mark(c.shared, "database_path");
  ImGui::SameLine();
  ImGui::BeginDisabled(!c.Idle() || c.shared.database.empty());
  const bool open = ImGui::Button("Open database");
  Mark(c.shared, "open_database");
  if (open) c.controller.OpenDatabase(c.shared.database);
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::TextDisabled("open: %s", st.database.empty() ? "none" : st.database.c_str());
  ImGui::SameLine();
  if (st.vocabulary_words > 0)
    ImGui::Text("| vocabulary %d words", st.vocabulary_words);
  else
    ImGui::TextDisabled("| no vocabulary (hue only)");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  ImGui::InputInt("##words", &words_, 50);
  ImGui::SameLine();
  ImGui::BeginDisabled(!c.Idle() || st.database.empty());
  if (ImGui::Button("Build vocabulary")) c.controller.BuildVocabulary(words_);
  ImGui::EndDisabled();

  const float list_width = 430;
  ImGui::BeginChild("##objects", {list_width, 0}, true);
  if (ImGui::BeginTable("objects", 4,
                        ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_ScrollY)) {
    ImGui::TableSetupColumn("name");
    ImGui::TableSetupColumn("views");
    ImGui::TableSetupColumn("features");
    ImGui::TableSetupColumn("learned");
    ImGui::TableHeadersRow();
    for (const ObjectInfo& o : st.objects) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      const bool clicked = ImGui::Selectable(o.name.c_str(), st.inspected == o.id, ImGuiSelectableFlags_SpanAllColumns);
      MarkField(c.shared, ("object " + o.name).c_str());
      if (clicked && c.Idle()) {
        c.controller.Inspect(o.id);
        confirm_delete_ = false;
      }
      ImGui::TableNextColumn();
      ImGui::Text("%d", o.views);
      ImGui::TableNextColumn();
      ImGui::Text("%d", o.features);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(o.created.substr(0, 16).c_str());
    }
    ImGui::EndTable();
  }
  if (st.objects.empty()) ImGui::TextDisabled(st.database.empty() ? "no database open" : "no objects yet");
  ImGui::EndChild();
  ImGui::SameLine();

  ImGui::BeginChild("##inspected", {0, 0}, true);
  const ObjectInfo* object = nullptr;
  for (const ObjectInfo& o : st.objects)
    if (o.id == st.inspected) object = &o;
  if (!object || !st.inspected_views) {
    ImGui::TextDisabled("select an object to see its views");
    ImGui::EndChild();
    return;
  }
  if (rename_for_ != object->id) rename_ = object->name, rename_for_ = object->id;
  ImGui::SetNextItemWidth(200);
  ImGui::InputText("##rename", &rename_);
  ImGui::SameLine();
  ImGui::BeginDisabled(!c.Idle() || rename_.empty() || rename_ == object->name);
  if (ImGui::Button("Rename")) c.controller.Rename(object->id, rename_);
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (!confirm_delete_) {
    if (ImGui::Button("Delete")) confirm_delete_ = true;
  } else {
    ImGui::PushStyleColor(ImGuiCol_Button, IM_COL32(170, 40, 40, 255));
    if (ImGui::Button("Really delete it") && c.Idle()) {
      c.controller.Delete(object->id);
      confirm_delete_ = false;
    }
    ImGui::PopStyleColor();
    ImGui::SameLine();
    if (ImGui::Button("Keep it")) confirm_delete_ = false;
  }

  const std::vector<ViewRecord>& views = *st.inspected_views;
  if (thumbnails_for_ != &views) {
    thumbnails_.clear();
    for (const ViewRecord& v : views) {
      thumbnails_.push_back(std::make_unique<Texture>());
      thumbnails_.back()->Upload(v.thumbnail);
    }
    thumbnails_for_ = &views;
  }
  // One row per view: thumbnail, what it is, its hue histogram.
  for (size_t i = 0; i < views.size(); ++i) {
    const ViewRecord& v = views[i];
    ImGui::PushID(static_cast<int>(i));
    const Texture& t = *thumbnails_[i];
    const float th = 48;
    if (!t.empty())
      ImGui::Image(t.id(), {th * static_cast<float>(t.width()) / static_cast<float>(t.height()), th});
    else
      ImGui::Dummy({th, th});
    ImGui::SameLine();
    ImGui::BeginGroup();
    ImGui::Text("%s %s%s", v.representation.c_str(), v.accumulated ? "accumulated after move " : "move ",
                std::to_string(v.step).c_str());
    ImGui::TextDisabled("%d features", v.features());
    ImGui::EndGroup();
    ImGui::SameLine(330);
    HueHistogram(v.appearance.hue, {ImGui::GetContentRegionAvail().x, th});
    ImGui::PopID();
  }
  ImGui::EndChild();
}

}  // namespace saccade::ui
