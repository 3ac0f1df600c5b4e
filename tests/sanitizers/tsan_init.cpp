// Linked into every executable of a ThreadSanitizer build (-DSACCADE_TSAN=ON); runs before main().
// Two libraries that Debian builds without TSan synchronise in ways TSan cannot see:
// - OpenCV runs cv::parallel_for_ on TBB: TSan reports every parallel loop body as a race with the
//   thread that started it. OpenCV runs its loops serially here, so what TSan checks is Saccade's
//   own threads (the controller's worker and the UI thread, the cameras' reader threads) and the
//   libraries they call.
// - spdlog's registry is a function-local static inside libspdlog.so, whose guard's fast path is
//   not instrumented: the first log line from two threads at once reads as a race. It is made
//   here, on the main thread, as the program's main() does before it starts any thread.
#include <spdlog/spdlog.h>

#include <opencv2/core/utility.hpp>

namespace {
const bool kInitialised = [] {
  cv::setNumThreads(0);
  (void)spdlog::default_logger_raw();
  return true;
}();
}  // namespace
