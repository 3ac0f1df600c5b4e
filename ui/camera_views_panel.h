#pragma once
// The four camera views (peripheral pair above, foveal pair below) with the step's overlays: the
// peripheral hypotheses by colour with their ids (click one to choose it, double-click to look at
// it), the features by state, the gaze target at the foveal centre and the points recognised.

#include "ui/panel.h"

namespace saccade::ui {

class CameraViewsPanel {
 public:
  void Draw(PanelContext& c);
};

}  // namespace saccade::ui
