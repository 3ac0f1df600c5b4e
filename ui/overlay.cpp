#include "ui/overlay.h"

#include <cmath>
#include <string>

namespace saccade::ui {

ImU32 StateColour(FeatureState state) {
  switch (state) {
    case FeatureState::kConfirmed:
      return IM_COL32(0, 220, 0, 255);
    case FeatureState::kCandidate:
      return IM_COL32(0, 140, 255, 255);
    case FeatureState::kHypothesis:
      return IM_COL32(255, 230, 0, 255);
    default:
      return IM_COL32(255, 255, 255, 160);
  }
}

ImU32 HypothesisColour(int id) {
  static const ImU32 palette[] = {IM_COL32(255, 80, 80, 255),  IM_COL32(80, 200, 255, 255), IM_COL32(255, 200, 40, 255),
                                  IM_COL32(160, 255, 80, 255), IM_COL32(255, 90, 255, 255), IM_COL32(80, 255, 200, 255),
                                  IM_COL32(255, 150, 60, 255), IM_COL32(150, 140, 255, 255)};
  return palette[static_cast<size_t>(id < 0 ? 0 : id) % (sizeof palette / sizeof palette[0])];
}

void DrawFeatures(ImDrawList* draw, const ViewPlacement& at, const ViewState& view) {
  for (size_t i = 0; i < view.state.size() && i < view.left_px.size(); ++i) {
    const FeatureState s = view.state[i];
    // Squares, not circles: a few thousand points a frame, and 4 vertices each keep the software
    // renderer (llvmpipe) within the frame budget.
    const ImVec2 p = at.ToScreen(view.left_px[i]);
    const float r = s == FeatureState::kOther ? 1.0f : 2.0f;
    draw->AddRectFilled({p.x - r, p.y - r}, {p.x + r, p.y + r}, StateColour(s));
  }
}

bool HypothesisCentre(const ViewState& view, const Hypothesis& h, cv::Point2f* centre) {
  cv::Point2f sum(0, 0);
  int n = 0;
  for (int i : h.points) {
    if (i < 0 || static_cast<size_t>(i) >= view.left_px.size()) continue;
    sum += view.left_px[static_cast<size_t>(i)];
    ++n;
  }
  if (n == 0) return false;
  *centre = sum / static_cast<float>(n);
  return true;
}

void DrawHypotheses(ImDrawList* draw, const ViewPlacement& at, const ViewState& view,
                    const std::vector<Hypothesis>& hypotheses, int selected) {
  for (const Hypothesis& h : hypotheses) {
    const ImU32 colour = HypothesisColour(h.id);
    for (int i : h.points)
      if (i >= 0 && static_cast<size_t>(i) < view.left_px.size()) {
        const ImVec2 p = at.ToScreen(view.left_px[static_cast<size_t>(i)]);
        draw->AddRectFilled({p.x - 2, p.y - 2}, {p.x + 2, p.y + 2}, colour);
      }
    cv::Point2f c;
    if (!HypothesisCentre(view, h, &c)) continue;
    const ImVec2 p = at.ToScreen(c);
    const std::string label = std::to_string(h.id);
    draw->AddRectFilled({p.x - 8, p.y - 8}, {p.x + 8, p.y + 8}, IM_COL32(0, 0, 0, 200), 3);
    draw->AddText({p.x - 4.0f * static_cast<float>(label.size()), p.y - 7}, colour, label.c_str());
    if (h.id == selected) draw->AddCircle(p, 16, IM_COL32(255, 255, 255, 255), 24, 2.5f);
  }
}

int HypothesisAt(const ViewState& view, const std::vector<Hypothesis>& hypotheses, const cv::Point2f& px,
                 float radius) {
  int best = -1;
  float best_d = radius;
  for (const Hypothesis& h : hypotheses) {
    cv::Point2f c;
    if (HypothesisCentre(view, h, &c)) {
      const float d = std::hypot(c.x - px.x, c.y - px.y);
      if (d <= best_d) best_d = d, best = h.id;
    }
    for (int i : h.points) {
      if (i < 0 || static_cast<size_t>(i) >= view.left_px.size()) continue;
      const cv::Point2f q = view.left_px[static_cast<size_t>(i)];
      const float d = std::hypot(q.x - px.x, q.y - px.y);
      if (d < best_d) best_d = d, best = h.id;
    }
  }
  return best;
}

}  // namespace saccade::ui
