#pragma once
// The 3-D view: the step's peripheral and foveal point clouds in the world (coloured by state, or
// by hypothesis while one is chosen), the four cameras of the head as frustums, the gaze target
// and the table. Rendered by VTK offscreen into a texture on the UI thread, only when the
// snapshot or the viewpoint changes (drag to turn, wheel to zoom).

#include <memory>

#include "ui/panel.h"

namespace saccade::ui {

class SceneViewPanel {
 public:
  SceneViewPanel();
  ~SceneViewPanel();
  void Draw(PanelContext& c);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace saccade::ui
