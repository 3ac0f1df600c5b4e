#pragma once
// The head's joints (angle within its limits) and the devices' status; in simulation, another
// scene file can be opened.

#include "ui/panel.h"

namespace saccade::ui {

class HeadPanel {
 public:
  void Draw(PanelContext& c);
};

}  // namespace saccade::ui
