#pragma once
// Two independent jobs at once.

#include <exception>
#include <opencv2/core/utility.hpp>
#include <thread>

namespace saccade {

/// Runs `first` and `second` at once, each on a thread of its own; rethrows the first job's
/// exception, else the second's. OpenCV runs a parallel_for_ inside another one serially (one
/// flag for the whole process), so started from OpenCV's pool each job's own OpenCV calls stay
/// on its thread. Two threads of their own (std::async) would instead race for the pool: only
/// the first to ask gets it, and the other job, run serially beside it, finishes far behind.
template <class First, class Second>
void RunBoth(First&& first, Second&& second) {
  std::exception_ptr failed[2];
  auto run = [&](int i) {
    try {
      if (i == 0)
        first();
      else
        second();
    } catch (...) {
      failed[i] = std::current_exception();
    }
  };
  cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& r) {
    if (r.size() == 2) {
      // Not split: another parallel_for_ runs (a window thread's, or one this is called from),
      // and OpenCV runs this one serially; the second job gets a thread of its own.
      std::thread second_job([&] { run(1); });
      run(0);
      second_job.join();
      return;
    }
    for (int i = r.start; i < r.end; ++i) run(i);
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
}

}  // namespace saccade
