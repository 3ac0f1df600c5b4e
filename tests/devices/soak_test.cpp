// Soak: the teaching program's engine for 500 session steps (SACCADE_SOAK_STEPS) on the simulated
// head, through the controller as the window drives it: sessions one after another on the default
// scene (the simulated teacher answers every request to move), each recognising with the database
// and saved into it; the database is kept at five objects by deleting the oldest, and its
// vocabulary is built after the third session, so later sessions recognise with bags of features.
// Memory (heap in use from mallinfo2, and resident set) is sampled after every session; after the
// warm-up (the first fifth of the steps) it must stop growing. The curve is written as CSV
// (SACCADE_SOAK_CSV, default soak_memory.csv in the working directory: build/*/tests under ctest).
// Needs an X display.
#include <gtest/gtest.h>
#include <malloc.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>

#include "devices/sim/renderer.h"
#include "devices/sim/sim_devices.h"
#include "engine/session/controller.h"
#include "engine/util/data_dir.h"

namespace saccade {
namespace {
using namespace std::chrono_literals;

struct Sample {
  uint64_t steps = 0;
  double heap_mib = 0, rss_mib = 0;
  bool saved = false;  ///< the session was saved (and the oldest object deleted at the bound)
};

double HeapMiB() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd) / (1024.0 * 1024.0);
}

double RssMiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

/// Least-squares slope of y over x.
double Slope(const std::vector<Sample>& s, double Sample::*y) {
  double mx = 0, my = 0;
  for (const Sample& p : s) mx += static_cast<double>(p.steps), my += p.*y;
  mx /= static_cast<double>(s.size());
  my /= static_cast<double>(s.size());
  double sxy = 0, sxx = 0;
  for (const Sample& p : s) {
    const double dx = static_cast<double>(p.steps) - mx;
    sxy += dx * (p.*y - my);
    sxx += dx * dx;
  }
  return sxx > 0 ? sxy / sxx : 0;
}

/// Waits until every queued command has run, answering every request to move with the simulated
/// teacher meanwhile.
std::shared_ptr<const ControllerState> RunUntilIdle(SessionController& c) {
  auto idle = std::async(std::launch::async, [&c] { c.Wait(); });
  while (idle.wait_for(2ms) != std::future_status::ready)
    if (c.State()->waiting_for_teacher) c.MoveForMe();
  return c.State();
}

TEST(Soak, FiveHundredStepsOfTeachingAndRecognitionKeepMemoryFlat) {
  ASSERT_TRUE(sim::HaveDisplay()) << "needs an X display (run under xvfb-run)";
  const uint64_t target =
      std::getenv("SACCADE_SOAK_STEPS") ? std::strtoull(std::getenv("SACCADE_SOAK_STEPS"), nullptr, 10) : 500;
  const std::string dir = ::testing::TempDir() + "/saccade_soak_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string csv = std::getenv("SACCADE_SOAK_CSV") ? std::getenv("SACCADE_SOAK_CSV") : "soak_memory.csv";
  spdlog::set_level(spdlog::level::warn);  // the controller logs every step

  SessionController c;
  c.OpenDatabase(dir + "/objects.db");
  const std::string scene = AssetsDir() + "/scenes/default.json";
  c.OpenDevices([scene] { return std::make_unique<sim::SimDeviceSet>(scene, DefaultHeadDirectory(), 11); });
  auto state = RunUntilIdle(c);
  ASSERT_TRUE(state->error.empty()) << state->error;
  ASSERT_TRUE(state->devices_ready);

  std::vector<Sample> samples;
  std::vector<std::pair<int64_t, std::string>> saved;  // oldest first
  int sessions = 0, with_validation = 0, recognitions = 0, saves = 0, deletes = 0;
  const auto start = std::chrono::steady_clock::now();
  while (state->steps_run < target) {
    LearningOptions options;
    options.pushes = 3;
    c.NewSession(options);
    state = RunUntilIdle(c);
    ASSERT_TRUE(state->error.empty()) << "session " << sessions << ": " << state->error;
    ASSERT_TRUE(state->snapshot);
    const auto& hypotheses = state->snapshot->hypotheses;
    ASSERT_FALSE(hypotheses.empty()) << "session " << sessions << ": no hypothesis";
    c.Learn(hypotheses[static_cast<size_t>(sessions) % hypotheses.size()].id);
    state = RunUntilIdle(c);
    ASSERT_TRUE(state->error.empty()) << "session " << sessions << ": " << state->error;
    const LearningSnapshot& done = *state->snapshot;
    ASSERT_EQ(done.step, LearningStep::kDone) << "session " << sessions << ": " << done.error << " " << done.message;
    EXPECT_EQ(done.moves, 3) << "session " << sessions;
    for (const auto& answer : done.recognition) recognitions += answer.has_value() && answer->object >= 0;
    ++sessions;
    if (done.validated_moves > 0) {
      ++with_validation;
      const std::string name = "soak-" + std::to_string(sessions);
      c.Save(name);
      state = RunUntilIdle(c);
      ASSERT_TRUE(state->error.empty()) << "saving " << name << ": " << state->error;
      ASSERT_EQ(state->last_saved, name);
      ++saves;
      for (const ObjectInfo& o : state->objects)
        if (o.name == name) saved.emplace_back(o.id, name);
      if (saved.size() > 5) {
        c.Delete(saved.front().first);
        saved.erase(saved.begin());
        ++deletes;
      }
      if (saves == 3) c.BuildVocabulary(200);
      state = RunUntilIdle(c);
      ASSERT_TRUE(state->error.empty()) << state->error;
      EXPECT_LE(state->objects.size(), 5u);
    }
    samples.push_back({state->steps_run, HeapMiB(), RssMiB(), done.validated_moves > 0});
    std::printf("soak: session %d, %llu steps, %d validated, heap %.1f MiB, rss %.1f MiB\n", sessions,
                static_cast<unsigned long long>(state->steps_run), done.validated_moves, samples.back().heap_mib,
                samples.back().rss_mib);
    std::fflush(stdout);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  {
    std::ofstream out(csv);
    out << "steps,heap_mib,rss_mib,saved\n";
    for (const Sample& s : samples) out << s.steps << "," << s.heap_mib << "," << s.rss_mib << "," << s.saved << "\n";
  }
  // After the warm-up (the first fifth of the steps), memory must stop growing. It is compared at
  // one point of the cycle, after the sessions that were saved: after one that validated no move
  // (nothing saved, nothing deleted, the database's objects as they were) the heap stands about
  // 9 MiB lower, and where such sessions fall would tilt a trend line through all of them.
  std::vector<Sample> after;
  for (const Sample& s : samples)
    if (s.steps >= target / 5 && s.saved) after.push_back(s);
  ASSERT_GE(after.size(), 10u) << "too few sessions after the warm-up to see a trend";
  const double heap_slope_kib = Slope(after, &Sample::heap_mib) * 1024.0;
  const double rss_slope_kib = Slope(after, &Sample::rss_mib) * 1024.0;
  double heap_max = 0, rss_max = 0, rss_warm_max = 0;
  for (const Sample& s : after) heap_max = std::max(heap_max, s.heap_mib), rss_max = std::max(rss_max, s.rss_mib);
  for (const Sample& s : samples)
    if (s.steps < target / 5) rss_warm_max = std::max(rss_warm_max, s.rss_mib);
  std::printf(
      "soak: %d sessions, %llu steps in %.0f s; %d saved, %d deleted, %d recognitions; after the warm-up "
      "(step %llu on): heap %.1f -> %.1f MiB (max %.1f, slope %.2f KiB/step), rss %.1f -> %.1f MiB (max %.1f, "
      "warm-up max %.1f, slope %.2f KiB/step); curve in %s\n",
      sessions, static_cast<unsigned long long>(state->steps_run), seconds, saves, deletes, recognitions,
      static_cast<unsigned long long>(after.front().steps), after.front().heap_mib, after.back().heap_mib, heap_max,
      heap_slope_kib, after.front().rss_mib, after.back().rss_mib, rss_max, rss_warm_max, rss_slope_kib, csv.c_str());

  EXPECT_GE(state->steps_run, target);
  EXPECT_GE(with_validation * 2, sessions) << "fewer than half the sessions validated a move";
  EXPECT_GE(deletes, 1) << "the database never reached its bound";
  EXPECT_GT(recognitions, 0) << "nothing was recognised";
  // A leak of one 640x480 colour image per step would be 900 KiB/step, of one step's SIFT
  // descriptors about 50 KiB/step: the bounds are well below either.
  EXPECT_LT(heap_slope_kib, 8.0) << "the heap grows after the warm-up";
  EXPECT_LT(heap_max - after.front().heap_mib, 16.0) << "the heap grew by more than 16 MiB after the warm-up";
  // The resident set is no trend line: it toggles between two levels about 11 MiB apart from one
  // session to the next (seen: 306 and 317 MiB; pages given back and taken again, the cause not
  // traced), so its slope depends on when the toggles fall (1 to 21 KiB/step in
  // runs with a flat heap). What must not happen is its peak rising: it may exceed the warm-up's
  // by less than 16 MiB over the 400 steps after it (a leak outside the heap, of GL buffers say,
  // of 40 KiB/step or more would fail).
  EXPECT_LT(rss_max - rss_warm_max, 16.0) << "the resident set's peak rose by more than 16 MiB after the warm-up";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace saccade
