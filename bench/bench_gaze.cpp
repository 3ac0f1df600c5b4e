// Gaze control: the time of one inverse-kinematics solve (target <= 1 ms) over random targets on
// the table, and the saccade durations that the simulated head's velocity and acceleration limits
// imply for those solutions (reported as counters, in seconds).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>

#include "engine/geometry/gaze.h"
#ifdef SACCADE_HAVE_SIM
#include "devices/sim/sim_head.h"
#endif

namespace saccade {
namespace {

struct Setup {
  Head head = LoadHead(DefaultHeadDirectory());
  JointState start = {0.22, 0.0, 0.0, 0.16, 0.13, -0.048, 0.048};  // the scenes' starting posture
  std::vector<Eigen::Vector3d> targets;
  Setup() {
    head.world_from_base.translation() = Eigen::Vector3d(0, 0, 0.38);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(0.4, 1.3), uy(-0.7, 0.7), uz(0.0, 0.15);
    while (targets.size() < 200) {
      const double z = uz(rng), y = uy(rng), x = ux(rng);  // in turn (the order of arguments is unspecified)
      const Eigen::Vector3d p(x, y, z);
      const double d = p.head<2>().norm();
      if (d >= 0.6 && d <= 1.4) targets.push_back(p);
    }
  }
};

const Setup& TheSetup() {
  static const Setup setup;
  return setup;
}

void BM_SolveGazeForATableTarget(benchmark::State& state) {
  const Setup& s = TheSetup();
  size_t k = 0;
  double iterations = 0, worst_px = 0;
  for (auto _ : state) {
    const GazeSolution g = SolveGaze(s.head, s.start, s.targets[k % s.targets.size()]);
    benchmark::DoNotOptimize(g.joints);
    iterations += g.iterations;
    worst_px = std::max(worst_px, g.max_residual_px);
    ++k;
  }
  state.counters["iterations"] = iterations / static_cast<double>(k);
  state.counters["worst_residual_px"] = worst_px;
}
BENCHMARK(BM_SolveGazeForATableTarget)->Unit(benchmark::kMicrosecond);

#ifdef SACCADE_HAVE_SIM
void BM_SaccadeDurationsOfTheSimulatedHead(benchmark::State& state) {
  const Setup& s = TheSetup();
  const sim::SimHead head(s.head.model, s.start);
  std::vector<JointState> solved;
  for (const auto& t : s.targets) solved.push_back(SolveGaze(s.head, s.start, t).joints);
  std::vector<double> durations;
  for (auto _ : state) {
    durations.clear();
    for (const auto& q : solved) durations.push_back(head.MoveDuration(s.start, q));
    benchmark::DoNotOptimize(durations.data());
  }
  std::sort(durations.begin(), durations.end());
  state.counters["median_saccade_s"] = durations[durations.size() / 2];
  state.counters["max_saccade_s"] = durations.back();
}
BENCHMARK(BM_SaccadeDurationsOfTheSimulatedHead)->Unit(benchmark::kMicrosecond);
#endif

}  // namespace
}  // namespace saccade

BENCHMARK_MAIN();
