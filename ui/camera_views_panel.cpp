#include "ui/camera_views_panel.h"

#include <algorithm>

#include "ui/layout.h"
#include "ui/overlay.h"

namespace saccade::ui {
namespace {
constexpr ImU32 kSegmentColour = IM_COL32(40, 220, 255, 255);
}  // namespace

void CameraViewsPanel::Draw(PanelContext& c) {
  const LearningSnapshot* snap = c.state.snapshot.get();
  if (snap != c.shared.uploaded) {
    for (CameraId cam : kAllCameras) {
      const cv::Mat empty;
      c.shared.views[static_cast<size_t>(Index(cam))].Upload(snap ? snap->frames.images[static_cast<size_t>(Index(cam))]
                                                                  : empty);
    }
    c.shared.uploaded = snap;
  }
  c.shared.placed.clear();
  PlaceWindow(Region::kCameras, c.shared.tall_bottom);
  ImGui::Begin("Cameras", nullptr, kFixedWindow);
  // Two rows of two 4:3 views, each under its name, with the legend below: as large as fits.
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float line = ImGui::GetTextLineHeightWithSpacing(), gap = ImGui::GetStyle().ItemSpacing.y;
  const float h = std::min((avail.x - ImGui::GetStyle().ItemSpacing.x) / 2 * 3 / 4, (avail.y - 3 * line - 3 * gap) / 2);
  const float w = h * 4 / 3;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const bool choosing = snap && snap->step == LearningStep::kHypotheses;
  for (int row = 0; row < 2; ++row) {
    for (int col = 0; col < 2; ++col) {
      const CameraId cam = kAllCameras[static_cast<size_t>(row * 2 + col)];
      if (col == 1) ImGui::SameLine();
      ImGui::BeginGroup();
      ImGui::TextUnformatted(CameraName(cam).c_str());
      const Texture& tex = c.shared.views[static_cast<size_t>(Index(cam))];
      if (tex.empty()) {
        ImGui::Dummy({w, h});
        const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
        draw->AddRect(a, b, IM_COL32(120, 120, 120, 255));
        draw->AddText({a.x + 10, a.y + h / 2}, IM_COL32(200, 200, 200, 255),
                      c.state.busy ? "waiting for the cameras..." : "no images yet");
        ImGui::EndGroup();
        continue;
      }
      ImGui::Image(tex.id(), {w, h});
      Mark(c.shared, ("view_" + CameraName(cam)).c_str());
      const ViewPlacement at{ImGui::GetItemRectMin(), w / static_cast<float>(tex.width())};
      const bool clicked = ImGui::IsItemClicked(ImGuiMouseButton_Left);
      const bool double_clicked = ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left);
      if (snap && cam == CameraId::kPeripheralLeft) {
        if (choosing) {
          DrawHypotheses(draw, at, snap->peripheral, snap->hypotheses,
                         c.shared.selected_hypothesis >= 0 ? c.shared.selected_hypothesis : snap->chosen);
          for (const Hypothesis& hyp : snap->hypotheses) {
            cv::Point2f centre;
            if (HypothesisCentre(snap->peripheral, hyp, &centre))
              c.shared.placed.push_back(
                  {hyp.id, at.ToScreen(centre), static_cast<int>(hyp.points.size()), hyp.centroid});
          }
          if (clicked || double_clicked) {
            const int id =
                HypothesisAt(snap->peripheral, snap->hypotheses, at.ToImage(ImGui::GetMousePos()), 12.0f / at.scale);
            if (id >= 0) c.shared.selected_hypothesis = id;
            if (id >= 0 && double_clicked && c.Idle()) c.controller.Learn(id);
          }
          if (ImGui::IsItemHovered()) {
            const int id =
                HypothesisAt(snap->peripheral, snap->hypotheses, at.ToImage(ImGui::GetMousePos()), 12.0f / at.scale);
            if (id >= 0) ImGui::SetTooltip("hypothesis %d: click to choose, double-click to look at it", id);
          }
        } else {
          DrawFeatures(draw, at, snap->peripheral);
        }
      }
      if (snap && cam == CameraId::kFovealLeft) {
        if (snap->segment_outline.size() >= 3) {
          // The object's segment where the head looks (plane plus parallax against the table).
          std::vector<ImVec2> outline;
          for (const cv::Point2f& p : snap->segment_outline) outline.push_back(at.ToScreen(p));
          draw->AddPolyline(outline.data(), static_cast<int>(outline.size()), kSegmentColour, ImDrawFlags_Closed, 2.0f);
        }
        DrawFeatures(draw, at, snap->foveal);
        for (int i : snap->recognised)
          if (i >= 0 && static_cast<size_t>(i) < snap->foveal.left_px.size())
            draw->AddCircle(at.ToScreen(snap->foveal.left_px[static_cast<size_t>(i)]), 4, IM_COL32(255, 0, 255, 255));
      }
      if (snap && (cam == CameraId::kFovealLeft || cam == CameraId::kFovealRight) &&
          snap->step != LearningStep::kHypotheses) {
        // The saccade centres the target in both foveal cameras.
        const ImVec2 m{at.origin.x + w / 2, at.origin.y + h / 2};
        draw->AddLine({m.x - 10, m.y}, {m.x + 10, m.y}, IM_COL32(255, 60, 60, 255), 1.5f);
        draw->AddLine({m.x, m.y - 10}, {m.x, m.y + 10}, IM_COL32(255, 60, 60, 255), 1.5f);
      }
      ImGui::EndGroup();
    }
  }
  // The legend.
  const auto dot = [&](ImU32 colour, const char* what) {
    const ImVec2 p = ImGui::GetCursorScreenPos();
    draw->AddCircleFilled({p.x + 5, p.y + 8}, 4, colour);
    ImGui::Dummy({12, 14});
    ImGui::SameLine();
    ImGui::TextUnformatted(what);
    ImGui::SameLine();
  };
  dot(StateColour(FeatureState::kConfirmed), "confirmed");
  dot(StateColour(FeatureState::kCandidate), "candidate");
  dot(StateColour(FeatureState::kHypothesis), "hypothesis");
  dot(StateColour(FeatureState::kOther), "other");
  dot(IM_COL32(255, 0, 255, 255), "recognised");
  dot(kSegmentColour, "segment where the head looks");
  ImGui::NewLine();
  ImGui::End();
}

}  // namespace saccade::ui
