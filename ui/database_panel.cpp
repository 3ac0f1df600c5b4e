#include "ui/database_panel.h"

#include <imgui_stdlib.h>

#include <algorithm>

namespace saccade::ui {

void HueHistogram(const std::vector<float>& hue, ImVec2 size, int chroma_levels) {
  ImGui::Dummy(size);
  if (hue.empty()) return;
  const size_t levels = chroma_levels > 1 && hue.size() % static_cast<size_t>(chroma_levels) == 0
                            ? static_cast<size_t>(chroma_levels)
                            : 1;
  const size_t bins = hue.size() / levels;
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(a, b, IM_COL32(30, 30, 36, 255));
  std::vector<float> totals(bins, 0.0f);
  for (size_t i = 0; i < hue.size(); ++i) totals[i / levels] += hue[i];
  const float top = *std::max_element(totals.begin(), totals.end());
  if (top <= 0) return;
  const float w = (b.x - a.x) / static_cast<float>(bins);
  for (size_t i = 0; i < bins; ++i) {
    // Bin i covers hues [i, i + 1) / n of the circle: drawn in its own hue, each chroma level in
    // its own saturation.
    const float x = a.x + w * static_cast<float>(i);
    float y = b.y;
    for (size_t j = 0; j < levels; ++j) {
      const float saturation =
          levels == 1 ? 0.85f : 0.2f + 0.75f * static_cast<float>(j + 1) / static_cast<float>(levels);
      const ImU32 colour = ImColor::HSV((static_cast<float>(i) + 0.5f) / static_cast<float>(bins), saturation, 0.95f);
      const float h = (b.y - a.y) * hue[i * levels + j] / top;
      draw->AddRectFilled({x + 0.5f, y - h}, {x + w - 0.5f, y}, colour);
      y -= h;
    }
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("saturation-weighted hue histogram, %zu hue bins x %zu chroma levels", bins, levels);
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

  ImGui::BeginChild("##right", {0, 0}, true);
  if (ImGui::BeginTabBar("database_tabs")) {
    if (ImGui::BeginTabItem("Object")) {
      DrawObject(c);
      ImGui::EndTabItem();
    }
    const bool recheck_open = ImGui::BeginTabItem("Re-check recognition");
    Mark(c.shared, "tab_recheck");
    if (recheck_open) {
      DrawRecheck(c);
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  ImGui::EndChild();
}

void DatabasePanel::DrawRecheck(PanelContext& c) {
  const ControllerState& st = c.state;
  ImGui::BeginDisabled(!c.Idle() || st.database.empty());
  const bool run = ImGui::Button("Re-check now");
  Mark(c.shared, "recheck");
  if (run) c.controller.Recheck();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::TextDisabled("each view of one move against the other sessions' views (leave one session out)");
  if (!st.recheck) return;
  if (st.recheck->empty()) ImGui::TextDisabled("the database holds no views");
  for (const ConfusionMatrix& m : *st.recheck) {
    ImGui::Text("%s: %.0f %% (%d of %d)%s", m.representation.c_str(), 100 * m.Accuracy(), m.correct, m.queries,
                m.skipped > 0 ? (", " + std::to_string(m.skipped) + " views without another session").c_str() : "");
    ConfusionGrid(m, 22);
  }
}

void DatabasePanel::DrawObject(PanelContext& c) {
  const ControllerState& st = c.state;
  if (export_path_.empty() && !st.database.empty())
    export_path_ = st.database.substr(0, st.database.find_last_of('.')) + "-export.json";
  ImGui::SetNextItemWidth(300);
  ImGui::InputText("##export", &export_path_);
  ImGui::SameLine();
  ImGui::BeginDisabled(!c.Idle() || st.database.empty() || export_path_.empty());
  if (ImGui::Button("Export all")) c.controller.Export({}, export_path_);
  ImGui::EndDisabled();
  const ObjectInfo* object = nullptr;
  for (const ObjectInfo& o : st.objects)
    if (o.id == st.inspected) object = &o;
  if (!object || !st.inspected_views) {
    ImGui::TextDisabled("select an object to see its views");
    return;
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(!c.Idle());
  if (ImGui::Button("Export this one")) c.controller.Export({object->id}, export_path_);
  ImGui::EndDisabled();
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
  // Merge into another object.
  ImGui::SameLine();
  ImGui::SetNextItemWidth(160);
  const char* into_name = "merge into...";
  for (const ObjectInfo& o : st.objects)
    if (o.id == merge_into_) into_name = o.name.c_str();
  if (ImGui::BeginCombo("##merge", into_name)) {
    for (const ObjectInfo& o : st.objects)
      if (o.id != object->id && ImGui::Selectable(o.name.c_str(), o.id == merge_into_))
        merge_into_ = static_cast<int>(o.id);
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(!c.Idle() || merge_into_ < 0 || merge_into_ == object->id);
  if (ImGui::Button("Merge")) {
    c.controller.Merge(object->id, merge_into_);
    merge_into_ = -1;
  }
  ImGui::EndDisabled();

  const std::vector<ViewRecord>& views = *st.inspected_views;
  if (thumbnails_for_ != &views) {
    thumbnails_.clear();
    for (const ViewRecord& v : views) {
      thumbnails_.push_back(std::make_unique<Texture>());
      thumbnails_.back()->Upload(v.thumbnail);
    }
    thumbnails_for_ = &views;
  }
  // One row per view: thumbnail, what it is, its hue histogram. Photographs are described by hue
  // alone (ImageViewOptions), the session's views with its chroma levels (LearningOptions::hue).
  static const int session_levels = LearningOptions{}.hue.chroma_bins;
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
    HueHistogram(v.appearance.hue, {ImGui::GetContentRegionAvail().x, th},
                 v.representation == "image" ? 1 : session_levels);
    ImGui::PopID();
  }
}

void ConfusionGrid(const ConfusionMatrix& m, float cell) {
  const size_t rows = m.counts.size(), cols = m.labels.size();
  if (rows == 0) return;
  // Row names on the left (the truth), the answers' initials above the columns.
  const float names = 140, header = ImGui::GetTextLineHeight() + 2;
  const ImVec2 at = ImGui::GetCursorScreenPos();
  const ImVec2 origin{at.x + names, at.y + header};
  ImGui::Dummy({names + cell * static_cast<float>(cols) + 4, header + cell * static_cast<float>(rows) + 4});
  ImDrawList* draw = ImGui::GetWindowDrawList();
  for (size_t a = 0; a < cols; ++a)
    draw->AddText({origin.x + cell * static_cast<float>(a) + 3, at.y}, IM_COL32(170, 170, 170, 255),
                  m.labels[a].substr(0, 2).c_str());
  for (size_t t = 0; t < rows; ++t)
    draw->AddText({at.x, origin.y + cell * static_cast<float>(t) + 3}, IM_COL32(200, 200, 200, 255),
                  m.labels[t].substr(0, 18).c_str());
  const ImVec2 mouse = ImGui::GetMousePos();
  for (size_t t = 0; t < rows; ++t) {
    int total = 0;
    for (int n : m.counts[t]) total += n;
    for (size_t a = 0; a < cols; ++a) {
      const int n = m.counts[t][a];
      const float share = total > 0 ? static_cast<float>(n) / static_cast<float>(total) : 0;
      const ImVec2 p0{origin.x + cell * static_cast<float>(a), origin.y + cell * static_cast<float>(t)};
      const ImVec2 p1{p0.x + cell - 1, p0.y + cell - 1};
      const ImU32 colour = n == 0   ? IM_COL32(40, 40, 48, 255)
                           : t == a ? IM_COL32(30, static_cast<int>(80 + 170 * share), 30, 255)
                                    : IM_COL32(static_cast<int>(80 + 170 * share), 30, 30, 255);
      draw->AddRectFilled(p0, p1, colour);
      if (n > 0) draw->AddText({p0.x + 3, p0.y + 3}, IM_COL32(255, 255, 255, 255), std::to_string(n).c_str());
      if (mouse.x >= p0.x && mouse.x < p1.x && mouse.y >= p0.y && mouse.y < p1.y && ImGui::IsWindowHovered())
        ImGui::SetTooltip("%s recognised as %s: %d of %d", m.labels[t].c_str(), m.labels[a].c_str(), n, total);
    }
  }
}

}  // namespace saccade::ui
