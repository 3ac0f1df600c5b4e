#pragma once
// A JSON of what the window shows, for scripts and the GUI test: the step, the prompt, the
// hypotheses with where they are on the screen (window pixels), the answers, the database, the
// last error, the frame times. Written to a temporary file and renamed, so a reader never sees
// half of it.

#include <string>
#include <vector>

#include "ui/panel.h"

namespace saccade::ui {

struct FrameTimes {
  std::vector<double> busy_ms, idle_ms;  ///< per frame, while the engine worked / while idle
  std::vector<double> drag_ms;           ///< per frame while a hand dragged an object on the table
  static double Quantile(std::vector<double> v, double q);
};

void WriteStatusFile(const std::string& path, const ControllerState& state, const UiShared& shared,
                     const FrameTimes& frames);

}  // namespace saccade::ui
