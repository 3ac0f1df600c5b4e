// Two jobs at once (engine/util/parallel.h): each on a thread of its own, from the top level and
// from inside another OpenCV parallel loop, and a job's exception reaches the caller.
#include "engine/util/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace saccade {
namespace {

/// Each job waits (up to a few seconds) for the other to have started: run one after the other,
/// the first would wait in vain.
struct Rendezvous {
  std::atomic<bool> started[2] = {false, false};
  std::thread::id thread[2];
  bool met[2] = {false, false};
  void Arrive(int i) {
    thread[i] = std::this_thread::get_id();
    started[i] = true;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!started[1 - i] && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    met[i] = started[1 - i];
  }
};

void ExpectTheJobsMet(const Rendezvous& r) {
  EXPECT_TRUE(r.met[0]) << "the first job ran without the second running beside it";
  EXPECT_TRUE(r.met[1]) << "the second job ran without the first running beside it";
  EXPECT_NE(r.thread[0], r.thread[1]);
}

TEST(RunBoth, RunsTheTwoJobsAtOnceOnTwoThreads) {
  Rendezvous r;
  RunBoth([&] { r.Arrive(0); }, [&] { r.Arrive(1); });
  ExpectTheJobsMet(r);
}

TEST(RunBoth, RunsThemAtOnceInsideAnotherParallelLoopToo) {
  // OpenCV runs the inner loop serially here: the second job must get a thread all the same.
  Rendezvous r;
  cv::parallel_for_(cv::Range(0, 1), [&](const cv::Range&) { RunBoth([&] { r.Arrive(0); }, [&] { r.Arrive(1); }); });
  ExpectTheJobsMet(r);
}

TEST(RunBoth, AJobsExceptionReachesTheCallerAfterBothRan) {
  std::atomic<bool> second_ran = false;
  EXPECT_THROW(
      RunBoth([] { throw std::invalid_argument("the first job's image is empty"); }, [&] { second_ran = true; }),
      std::invalid_argument);
  EXPECT_TRUE(second_ran);
  EXPECT_THROW(RunBoth([] {}, [] { throw std::out_of_range("the second job's index"); }), std::out_of_range);
}

}  // namespace
}  // namespace saccade
