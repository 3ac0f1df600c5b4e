#pragma once
// Recognition: per representation, the answer for the step's view of the object (the initial
// hypothesis after the saccade, the tracked object after a move), its distance, and the nearest
// objects drawn as bars (shorter is nearer).

#include "ui/panel.h"

namespace saccade::ui {

class RecognitionPanel {
 public:
  void Draw(PanelContext& c);
};

/// The answer's name as the database knows it ("unknown", "none" when nothing was recognised).
std::string AnswerName(const ControllerState& state, const RecognitionAnswer& answer);

}  // namespace saccade::ui
