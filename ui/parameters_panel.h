#pragma once
// The parameters of the next session (LearningOptions and the estimators' options inside it),
// edited on a copy and applied only when their Check() passes; otherwise the error is shown and
// the parameters in use stay.

#include "ui/panel.h"

namespace saccade::ui {

class ParametersPanel {
 public:
  void Draw(PanelContext& c);

 private:
  bool initialised_ = false;
  LearningOptions edit_;
};

}  // namespace saccade::ui
