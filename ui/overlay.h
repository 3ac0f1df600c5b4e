#pragma once
// Drawing on a camera view shown with ImGui::Image: feature points by state, hypotheses by
// colour with their ids. Image pixels map to the screen by `origin + scale * px`.

#include <imgui.h>

#include "engine/session/learning.h"

namespace saccade::ui {

struct ViewPlacement {
  ImVec2 origin{0, 0};
  float scale = 1;
  ImVec2 ToScreen(const cv::Point2f& px) const { return {origin.x + scale * px.x, origin.y + scale * px.y}; }
  cv::Point2f ToImage(const ImVec2& screen) const {
    return {(screen.x - origin.x) / scale, (screen.y - origin.y) / scale};
  }
};

/// The colour of a feature state: confirmed green, candidate blue, hypothesis yellow, other white.
ImU32 StateColour(FeatureState state);
/// A distinct colour per hypothesis id.
ImU32 HypothesisColour(int id);

/// Every point of `view` by its state.
void DrawFeatures(ImDrawList* draw, const ViewPlacement& at, const ViewState& view);
/// The points of each hypothesis (indices into `view`) in its colour, its id at their image
/// centroid, a ring around the `selected` one.
void DrawHypotheses(ImDrawList* draw, const ViewPlacement& at, const ViewState& view,
                    const std::vector<Hypothesis>& hypotheses, int selected);
/// The image centroid of a hypothesis's points (false when it has none in the view).
bool HypothesisCentre(const ViewState& view, const Hypothesis& h, cv::Point2f* centre);
/// The hypothesis with a point nearest `px` within `radius` image pixels, or -1.
int HypothesisAt(const ViewState& view, const std::vector<Hypothesis>& hypotheses, const cv::Point2f& px, float radius);

}  // namespace saccade::ui
