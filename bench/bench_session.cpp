// The teacher waits on this: the engine's time from "the teacher is done" to the foveal
// validation result (target <= 150 ms on the 2-core development machine), per stage, without the
// head's motion and without rendering. A session on the simulated head (the YCB scene
// ycb_five.json when the data is there, else the built-in default scene) is recorded once; each
// iteration replays it up to the move and times the two steps that follow the teacher (the grab
// after the move, the tracking, the saccade, the foveal validation) from the recorded images.
// The manual time is the engine time to the foveal result; counters give each stage and the time
// of the peripheral update that follows the result.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>

#include "devices/camera/replay.h"
#include "devices/sim/renderer.h"
#include "devices/sim/scene.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "devices/sim/sim_teacher.h"
#include "engine/session/learning.h"
#include "engine/session/recording.h"
#include "engine/util/data_dir.h"

namespace saccade {
namespace {
namespace fs = std::filesystem;

struct Recorded {
  std::string dir, error;
  Head head;
  int chosen = -1;
  std::unique_ptr<ReplayDevices> replay;
};

Recorded& TheRecording() {
  static Recorded r = [] {
    Recorded out;
    if (!sim::HaveDisplay()) {
      out.error = "needs an X display (run under xvfb-run)";
      return out;
    }
    out.dir = (fs::temp_directory_path() / ("saccade_bench_session_" + std::to_string(::getpid()))).string();
    fs::remove_all(out.dir);
    out.head = LoadHead(DefaultHeadDirectory());
    const bool ycb = fs::exists(fs::path(DataDir()) / "ycb" / "003_cracker_box");
    const std::string scene_file = AssetsDir() + (ycb ? "/scenes/ycb_five.json" : "/scenes/default.json");
    sim::LoadedScene scene = sim::LoadSceneFile(scene_file, out.head.model);
    out.head.world_from_base = scene.scene.WorldFromHeadBase();
    sim::SceneRenderer renderer(scene, out.head);
    sim::SimHead actuator(out.head.model, scene.scene.joints);
    sim::SimCameras cameras(renderer, actuator, false);
    sim::SimTeacher teacher(scene, renderer, out.head, actuator, "", 3);
    {
      SessionRecorder recorder(out.dir, {actuator.State(), actuator.Limits(), "", out.head.world_from_base});
      RecordingFrameSource rc(cameras, recorder);
      RecordingHead rh(actuator, recorder);
      RecordingTeacher rt(teacher, recorder);
      LearningOptions options;
      options.pushes = 1;
      LearningSession session(out.head, rh, rc, rt, options);
      const auto s = session.Run();
      if (s->validated_moves != 1) out.error = scene_file + ": the recorded move was not validated: " + s->message;
      out.chosen = s->chosen;
    }
    out.replay = std::make_unique<ReplayDevices>(out.dir);
    return out;
  }();
  return r;
}

void BM_TeacherDoneToFovealResult(benchmark::State& state) {
  Recorded& r = TheRecording();
  if (!r.error.empty()) {
    state.SkipWithError(r.error.c_str());
    return;
  }
  std::map<std::string, double> stages;
  double after_result = 0, n = 0;
  for (auto _ : state) {
    r.replay->Rewind();
    LearningOptions options;
    options.pushes = 1;
    options.chosen_hypothesis = r.chosen;
    LearningSession session(r.head, r.replay->head(), r.replay->cameras(), r.replay->teacher(), options);
    session.Step();  // peripheral hypotheses
    session.Step();  // saccade, foveal hypothesis
    const auto moved = session.Step();
    const auto validated = session.Step();
    if (validated->step != LearningStep::kDone) {
      state.SkipWithError(("the replayed move was not validated: " + validated->message).c_str());
      return;
    }
    state.SetIterationTime((moved->ResultMs() + validated->ResultMs()) / 1000);
    for (const auto* s : {moved.get(), validated.get()}) {
      for (const auto& t : s->timings) {
        if (t.device) continue;
        stages[t.name] += t.ms;
        if (t.after_result) after_result += t.ms;
      }
    }
    ++n;
  }
  for (const auto& [name, ms] : stages) state.counters[name + " ms"] = ms / n;
  state.counters["after the result (peripheral update, segments) ms"] = after_result / n;
}
BENCHMARK(BM_TeacherDoneToFovealResult)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace
}  // namespace saccade

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  auto& r = saccade::TheRecording();
  if (!r.dir.empty()) std::filesystem::remove_all(r.dir);
  return 0;
}
