#pragma once
// The controller's log, newest at the bottom, following it unless the user scrolled up.

#include "ui/panel.h"

namespace saccade::ui {

class LogPanel {
 public:
  void Draw(PanelContext& c);

 private:
  size_t shown_ = 0;
};

}  // namespace saccade::ui
