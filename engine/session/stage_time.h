#pragma once
// The wall time of one stage of a session's step, as the snapshot lists them.

#include <string>

namespace saccade {

struct StageTime {
  std::string name;
  double ms = 0;
  bool device = false;        ///< time spent in a device (teacher, head motion, grabbing or rendering)
  bool after_result = false;  ///< spent after the step's foveal result was in (the peripheral update)
};

}  // namespace saccade
