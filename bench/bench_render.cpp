// Rendering benchmark: all four cameras of the simulated head with ground truth (object id per
// pixel and depth) for one head state of the 5-object YCB scene (assets/scenes/ycb_five.json).
// Needs an X display (Xvfb) and the YCB data (SACCADE_DATA_DIR). Reports the time per frame and,
// as counters, where it goes: colour pass, id pass, read-back and conversion. And a person's hand
// on the simulated table of the default scene (what the worker does for each frame of a drag in
// the window's Table tab, and when the hand lets go).
#include <benchmark/benchmark.h>

#include <memory>

#include "devices/sim/renderer.h"
#include "devices/sim/sim_devices.h"
#include "engine/util/data_dir.h"

namespace saccade::sim {
namespace {

struct Fixture {
  Head head = LoadHead(DefaultHeadDirectory());
  std::unique_ptr<LoadedScene> scene;
  std::unique_ptr<SceneRenderer> renderer;
  std::string error;
  double first_frame_ms = 0;

  Fixture() {
    if (!HaveDisplay()) {
      error = "no X display (run under xvfb-run)";
      return;
    }
    if (!FindData("ycb")) {
      error = "YCB data not found under " + DataDir();
      return;
    }
    scene = std::make_unique<LoadedScene>(LoadSceneFile(AssetsDir() + "/scenes/ycb_five.json", head.model));
    renderer = std::make_unique<SceneRenderer>(*scene, head);
    first_frame_ms = renderer->Render(scene->scene.joints, true).timings.total_ms;  // uploads textures
  }
};

Fixture& Shared() {
  static Fixture fixture;
  return fixture;
}

void Render(benchmark::State& state, bool ground_truth) {
  Fixture& f = Shared();
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  RenderTimings sum;
  JointState q = f.scene->scene.joints;
  int64_t frames = 0;
  for (auto _ : state) {
    // Alternate between two nearby states so that nothing can be served from a cache.
    q[Index(JointId::kNeckYaw)] = (frames % 2) ? 0.01 : 0.0;
    const RenderedFrames r = f.renderer->Render(q, ground_truth);
    benchmark::DoNotOptimize(r.cameras[0].color.data);
    sum.color_ms += r.timings.color_ms;
    sum.id_ms += r.timings.id_ms;
    sum.readback_ms += r.timings.readback_ms;
    ++frames;
  }
  state.counters["colour_pass_ms"] = sum.color_ms / static_cast<double>(frames);
  state.counters["id_pass_ms"] = sum.id_ms / static_cast<double>(frames);
  state.counters["readback_ms"] = sum.readback_ms / static_cast<double>(frames);
  state.counters["first_frame_ms"] = f.first_frame_ms;
}

void BM_RenderFourCamerasWithGroundTruth(benchmark::State& state) { Render(state, true); }
void BM_RenderFourCamerasColourOnly(benchmark::State& state) { Render(state, false); }

void BM_LoadYcbScene(benchmark::State& state) {
  if (!FindData("ycb")) {
    state.SkipWithError("YCB data not found");
    return;
  }
  const HeadModel model = HeadModel::FromUrdfFile(DefaultHeadDirectory() + "/head.urdf");
  for (auto _ : state) {
    LoadedScene s = LoadSceneFile(AssetsDir() + "/scenes/ycb_five.json", model);
    benchmark::DoNotOptimize(s.meshes.data());
  }
}

SimDeviceSet* HandDevices(benchmark::State& state) {
  static std::unique_ptr<SimDeviceSet> devices;
  if (!HaveDisplay()) {
    state.SkipWithError("no X display (run under xvfb-run)");
    return nullptr;
  }
  if (!devices)
    devices = std::make_unique<SimDeviceSet>(AssetsDir() + "/scenes/default.json", DefaultHeadDirectory(), 1);
  return devices.get();
}

// One frame of a drag: the slide (its path tested against every other footprint) and the layout
// the window draws.
void BM_HandSlide(benchmark::State& state) {
  SimDeviceSet* devices = HandDevices(state);
  if (!devices) return;
  const TableObject soup = devices->Layout().objects[static_cast<size_t>(devices->Layout().Find("soup"))];
  int64_t n = 0;
  for (auto _ : state) {
    // 1 cm to and fro, as a pointer moves in a frame.
    const double y = soup.y + ((n++ % 2) ? 0.01 : 0.0);
    benchmark::DoNotOptimize(devices->Slide("soup", soup.x, y, soup.yaw));
    benchmark::DoNotOptimize(devices->Layout());
  }
}

// The hand lets go: the warnings (two id passes of the left peripheral camera, one of the right)
// and the left peripheral view after the move (a colour render).
void BM_HandLetGo(benchmark::State& state) {
  SimDeviceSet* devices = HandDevices(state);
  if (!devices) return;
  for (auto _ : state) benchmark::DoNotOptimize(devices->LetGo("soup"));
}

BENCHMARK(BM_RenderFourCamerasWithGroundTruth)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_RenderFourCamerasColourOnly)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_LoadYcbScene)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_HandSlide)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_HandLetGo)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace
}  // namespace saccade::sim

BENCHMARK_MAIN();
