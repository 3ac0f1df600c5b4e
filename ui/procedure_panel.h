#pragma once
// The procedure, step by step: where the session is, the teacher's prompt with "I moved it" and
// "Move it for me", the hypotheses to look at, naming and saving the learned object. Keys: N new
// session, L look at the chosen hypothesis, F find it by a move, Space "I moved it", M "Move it
// for me", Esc cancel, Enter in the name field saves.

#include "ui/panel.h"

namespace saccade::ui {

class ProcedurePanel {
 public:
  void Draw(PanelContext& c);
};

/// Starts a session with the parameters being edited (shared by the panel and the key N).
void StartSession(PanelContext& c);

}  // namespace saccade::ui
