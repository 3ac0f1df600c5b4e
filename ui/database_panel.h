#pragma once
// The object database for the operator: open a database; the objects with their views and
// features; rename, delete; an object's views with thumbnails, feature counts and hue histograms
// drawn as plots; the vocabulary.

#include <memory>
#include <vector>

#include "ui/panel.h"

namespace saccade::ui {

/// A confusion matrix as a grid of cells shaded by the row's share (correct on the diagonal in
/// green, confusions in red), the count in each cell, the labels on hover.
void ConfusionGrid(const ConfusionMatrix& m, float cell);

/// A hue histogram as bars, each hue bin in its own hue (scaled to the highest bin). With
/// `chroma_levels` > 1 (HueOptions::chroma_bins; hue-major entries) a bin's levels are stacked,
/// palest at the bottom; a length that the levels do not divide is drawn as hue alone.
void HueHistogram(const std::vector<float>& hue, ImVec2 size, int chroma_levels = 1);

class DatabasePanel {
 public:
  void Draw(PanelContext& c);

 private:
  std::string rename_;
  int64_t rename_for_ = -1;
  bool confirm_delete_ = false;
  int words_ = 200;
  std::string export_path_;
  int merge_into_ = -1;
  void DrawObject(PanelContext& c);
  void DrawRecheck(PanelContext& c);
  const std::vector<ViewRecord>* thumbnails_for_ = nullptr;
  std::vector<std::unique_ptr<Texture>> thumbnails_;
};

}  // namespace saccade::ui
