#include "ui/table_panel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "ui/overlay.h"

namespace saccade::ui {
namespace {

constexpr double kWheelTurn = 5.0 * M_PI / 180.0;  // radians per notch of the wheel
constexpr float kSidePanel = 360;                  // pixels beside the view

bool Contains(const std::vector<Eigen::Vector2d>& convex, const Eigen::Vector2d& p) {
  if (convex.size() < 3) return false;
  for (size_t i = 0; i < convex.size(); ++i) {
    const Eigen::Vector2d a = convex[i], b = convex[(i + 1) % convex.size()];
    const Eigen::Vector2d e = b - a, d = p - a;
    if (e.x() * d.y() - e.y() * d.x() < 0) return false;  // counter-clockwise: inside is on the left
  }
  return true;
}

std::vector<ImVec2> OnScreen(const TableViewPlacement& at, const std::vector<Eigen::Vector2d>& points) {
  std::vector<ImVec2> out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points) out.push_back(at.ToScreen(p.x(), p.y()));
  return out;
}

/// The footprint moved from where the object stands to (x, y, yaw): where the hand holds it.
std::vector<Eigen::Vector2d> Moved(const TableObject& o, double x, double y, double yaw) {
  const double c = std::cos(yaw - o.yaw), s = std::sin(yaw - o.yaw);
  std::vector<Eigen::Vector2d> out;
  for (const Eigen::Vector2d& p : o.footprint) {
    const Eigen::Vector2d d = p - Eigen::Vector2d(o.x, o.y);
    out.emplace_back(x + c * d.x() - s * d.y(), y + s * d.x() + c * d.y());
  }
  return out;
}

/// The object the head looks at: the one whose footprint is nearest the gaze target.
std::string LookedAt(const ControllerState& st, const TableLayout& table) {
  const LearningSnapshot* snap = st.snapshot.get();
  if (!snap || snap->step == LearningStep::kStart || snap->step == LearningStep::kHypotheses) return "";
  std::string best;
  double best_d = 0.15;  // metres: a gaze farther from every object looks at none
  for (const TableObject& o : table.objects) {
    const double d = std::hypot(o.x - snap->target.x(), o.y - snap->target.y());
    if (d < best_d) best = o.name, best_d = d;
  }
  return best;
}

}  // namespace

void TablePanel::Draw(PanelContext& c) {
  const ControllerState& st = c.state;
  c.shared.table_view.shown = false;
  if (!st.table) {
    ImGui::TextWrapped(
        "These devices have no table to arrange by hand: with a real head, move the objects with your own hands "
        "and press \"I moved it\". The simulated head (saccade gui --scene FILE) has one.");
    dragged_.clear();
    c.shared.dragged.clear();
    return;
  }
  // A hand moves objects while the head waits for it, or while it does nothing; not while it
  // follows a move (what it sees must not change under it).
  const bool can_arrange = !st.busy || st.waiting_for_teacher;
  if (!can_arrange && !dragged_.empty()) dragged_.clear();
  DrawView(c, *st.table, can_arrange);
  ImGui::SameLine();
  DrawSide(c, *st.table, can_arrange);
  c.shared.dragged = dragged_;
}

void TablePanel::DrawView(PanelContext& c, const TableLayout& table, bool can_arrange) {
  const ControllerState& st = c.state;
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const ImVec2 size{std::max(120.f, avail.x - kSidePanel), std::max(120.f, avail.y)};
  const ImVec2 corner = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("##table", size);
  Mark(c.shared, "table_view");
  const bool hovered = ImGui::IsItemHovered(), active = ImGui::IsItemActive();

  // The table and the head's base (x from 0) fill the view, with a margin.
  const double x_lo = std::min(0.0, table.min.x()) - 0.05, x_hi = table.max.x() + 0.05;
  const double y_lo = table.min.y() - 0.05, y_hi = table.max.y() + 0.05;
  const float scale = static_cast<float>(std::min(size.x / (y_hi - y_lo), size.y / (x_hi - x_lo)));
  TableViewPlacement& at = c.shared.table_view;
  at.shown = true;
  at.scale = scale;
  at.x_top = x_hi;
  at.y_left = y_hi;
  // Centred in the view.
  at.left = corner.x + 0.5f * (size.x - static_cast<float>((y_hi - y_lo) * scale));
  at.top = corner.y + 0.5f * (size.y - static_cast<float>((x_hi - x_lo) * scale));

  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->PushClipRect(corner, {corner.x + size.x, corner.y + size.y}, true);
  draw->AddRectFilled(corner, {corner.x + size.x, corner.y + size.y}, IM_COL32(24, 24, 28, 255));
  draw->AddRectFilled(at.ToScreen(table.max.x(), table.max.y()), at.ToScreen(table.min.x(), table.min.y()),
                      IM_COL32(92, 70, 48, 255));
  // What each camera sees of the table.
  for (CameraId cam : kAllCameras) {
    const auto i = static_cast<size_t>(Index(cam));
    const bool foveal = cam == CameraId::kFovealLeft || cam == CameraId::kFovealRight;
    const TableCameraView view = CameraOnTable(st.world_from_cameras[i], st.intrinsics[i], foveal);
    if (view.outline.empty()) continue;
    const std::vector<ImVec2> outline = OnScreen(at, view.outline);
    const ImU32 colour = foveal ? IM_COL32(255, 200, 60, 170) : IM_COL32(120, 180, 255, 150);
    draw->AddPolyline(outline.data(), static_cast<int>(outline.size()), colour, ImDrawFlags_Closed, 1.5f);
  }
  const ImVec2 head =
      at.ToScreen(st.world_from_cameras[0].translation().x(), st.world_from_cameras[0].translation().y());
  draw->AddCircleFilled(head, 6, IM_COL32(120, 180, 255, 255));
  draw->AddText({head.x + 8, head.y - 6}, IM_COL32(170, 200, 255, 255), "head");

  // Pick up an object under the pointer; slide it while the button is held; let go.
  const Eigen::Vector2d pointer = at.ToWorld(ImGui::GetIO().MousePos);
  if (can_arrange && ImGui::IsItemActivated()) {
    for (const TableObject& o : table.objects)
      if (Contains(o.footprint, pointer)) {
        dragged_ = selected_ = o.name;
        grab_offset_ = Eigen::Vector2d(o.x, o.y) - pointer;
        drag_yaw_ = o.yaw;
        last_sent_ = Eigen::Vector2d(o.x, o.y);
        last_sent_yaw_ = o.yaw;
        slid_ = false;
      }
  }
  const int dragged = dragged_.empty() ? -1 : table.Find(dragged_);
  if (dragged < 0) dragged_.clear();
  Eigen::Vector2d held = pointer + grab_offset_;
  if (dragged >= 0) {
    if (hovered || active) drag_yaw_ += kWheelTurn * ImGui::GetIO().MouseWheel;
    const bool let_go = !active;
    const bool changed = (held - last_sent_).norm() > 1e-4 || std::abs(drag_yaw_ - last_sent_yaw_) > 1e-6;
    // A click that did not move it selects it and is no move.
    if (changed || (let_go && slid_)) {
      c.controller.SlideObject(dragged_, held.x(), held.y(), drag_yaw_, let_go);
      last_sent_ = held;
      last_sent_yaw_ = drag_yaw_;
      slid_ = true;
    }
    if (let_go) dragged_.clear();
  }

  const std::string looked_at = LookedAt(st, table);
  for (const TableObject& o : table.objects) {
    const std::vector<ImVec2> outline = OnScreen(at, o.footprint);
    const bool held_now = o.name == dragged_;
    // A colour of its own, kept when other objects come or go.
    const int colour = static_cast<int>(std::hash<std::string>{}(o.name) % 1000);
    const ImU32 fill = HypothesisColour(colour) & (held_now ? 0xe0ffffffu : 0xa0ffffffu);
    draw->AddConvexPolyFilled(outline.data(), static_cast<int>(outline.size()), fill);
    const bool marked = o.name == selected_ || held_now;
    draw->AddPolyline(outline.data(), static_cast<int>(outline.size()),
                      marked ? IM_COL32(255, 255, 255, 255) : IM_COL32(20, 20, 20, 255), ImDrawFlags_Closed,
                      marked ? 2.5f : 1.0f);
    const ImVec2 centre = at.ToScreen(o.x, o.y);
    const ImVec2 text = ImGui::CalcTextSize(o.name.c_str());
    draw->AddText({centre.x - text.x / 2, centre.y - text.y / 2}, IM_COL32(255, 255, 255, 255), o.name.c_str());
    if (o.name == looked_at) draw->AddCircle(centre, 0.12f * scale, IM_COL32(255, 60, 60, 255), 32, 2.0f);
  }
  if (dragged >= 0 && !dragged_.empty()) {
    // Where the hand is: the object stays short of it when it met another object or the edge.
    const TableObject& o = table.objects[static_cast<size_t>(dragged)];
    const std::vector<ImVec2> ghost = OnScreen(at, Moved(o, held.x(), held.y(), drag_yaw_));
    draw->AddPolyline(ghost.data(), static_cast<int>(ghost.size()), IM_COL32(255, 255, 255, 110), ImDrawFlags_Closed,
                      1.0f);
  }
  const LearningSnapshot* snap = st.snapshot.get();
  if (snap && snap->step != LearningStep::kStart && snap->step != LearningStep::kHypotheses) {
    const ImVec2 g = at.ToScreen(snap->target.x(), snap->target.y());
    draw->AddLine({g.x - 6, g.y}, {g.x + 6, g.y}, IM_COL32(255, 60, 60, 255), 2);
    draw->AddLine({g.x, g.y - 6}, {g.x, g.y + 6}, IM_COL32(255, 60, 60, 255), 2);
  }
  draw->PopClipRect();
}

void TablePanel::DrawSide(PanelContext& c, const TableLayout& table, bool can_arrange) {
  const ControllerState& st = c.state;
  ImGui::BeginGroup();
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + kSidePanel - 16);
  if (can_arrange) {
    ImGui::TextDisabled("Drag an object to move it; turn the wheel while dragging to turn it. Then \"I moved it\".");
  } else {
    ImGui::TextDisabled("The head is following the move: the table can be arranged again when it waits for you.");
  }
  if (ImGui::BeginListBox("##objects", {kSidePanel - 16, 6 * ImGui::GetTextLineHeightWithSpacing()})) {
    for (const TableObject& o : table.objects) {
      char label[160];
      std::snprintf(label, sizeof label, "%s  (%.2f, %.2f) m, %.0f deg", o.name.c_str(), o.x, o.y, o.yaw * 180 / M_PI);
      if (ImGui::Selectable(label, o.name == selected_)) selected_ = o.name;
    }
    ImGui::EndListBox();
  }
  const bool known = table.Find(selected_) >= 0;
  ImGui::BeginDisabled(!can_arrange || !known);
  const bool remove = ImGui::Button("Take it away");
  Mark(c.shared, "take_away");
  ImGui::EndDisabled();
  if (remove) c.controller.RemoveObject(selected_);

  addable_ = std::clamp(addable_, 0, std::max(0, static_cast<int>(table.addable.size()) - 1));
  ImGui::SetNextItemWidth(200);
  if (ImGui::BeginCombo("##addable",
                        table.addable.empty() ? "" : table.addable[static_cast<size_t>(addable_)].c_str())) {
    for (size_t i = 0; i < table.addable.size(); ++i)
      if (ImGui::Selectable(table.addable[i].c_str(), static_cast<int>(i) == addable_)) addable_ = static_cast<int>(i);
    ImGui::EndCombo();
  }
  Mark(c.shared, "addable");
  ImGui::SameLine();
  ImGui::BeginDisabled(!can_arrange || table.addable.empty());
  const bool add = ImGui::Button("Put on the table");
  Mark(c.shared, "put_on_table");
  ImGui::EndDisabled();
  if (add) c.controller.AddObject(table.addable[static_cast<size_t>(addable_)]);

  // The last move by hand: where it stopped, and what the simulated teacher would not have done.
  const HandMove& m = st.hand_move;
  if (!m.object.empty()) {
    ImGui::Separator();
    ImGui::Text("%s: (%.3f, %.3f) m, %.0f deg", m.object.c_str(), m.x, m.y, m.yaw * 180 / M_PI);
    if (!m.stopped_by.empty()) ImGui::TextWrapped("It stopped at %s.", m.stopped_by.c_str());
    ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 190, 80, 255));
    for (const std::string& w : m.warnings) ImGui::TextWrapped("Warning: %s", w.c_str());
    ImGui::PopStyleColor();
    if (!m.warnings.empty()) Mark(c.shared, "hand_warning");
    if (!m.left_view.empty()) {
      // What the head will see of it: the next frame of the left peripheral camera.
      if (m.left_view.data != shown_view_) {
        view_.Upload(m.left_view);
        shown_view_ = m.left_view.data;
      }
      ImGui::TextDisabled("peripheral_left sees now:");
      // As wide as the side panel, or as tall as the room left under it (the window must not
      // scroll: the wheel turns the object).
      const float aspect = static_cast<float>(view_.height()) / static_cast<float>(view_.width());
      const float h = std::min((kSidePanel - 16) * aspect, ImGui::GetContentRegionAvail().y - 4);
      if (h > 16) ImGui::Image(view_.id(), {h / aspect, h});
      Mark(c.shared, "hand_view");
    }
  }
  ImGui::PopTextWrapPos();
  ImGui::EndGroup();
}

}  // namespace saccade::ui
