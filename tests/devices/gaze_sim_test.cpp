// Saccades on simulated YCB scenes: after looking at a peripheral hypothesis, the object that is
// that hypothesis's majority (by the simulator's ground truth, which the engine never sees) must
// cover the centre pixel of both foveal images. Needs an X display and the YCB data.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "devices/sim/random_scene.h"
#include "devices/sim/renderer.h"
#include "devices/sim/sim_cameras.h"
#include "devices/sim/sim_head.h"
#include "engine/geometry/stereo.h"
#include "engine/hypotheses/perception.h"
#include "engine/session/look.h"
#include "engine/util/data_dir.h"
#include "tests/support/test_data.h"
#include "tests/support/ycb_scenes.h"

namespace saccade::sim {
namespace {
namespace fs = std::filesystem;

TEST(GazeOnSimulatedYcbScenes, TheMajorityObjectOfAHypothesisCoversBothFovealCentresAfterTheSaccade) {
  ASSERT_TRUE(HaveDisplay()) << "needs an X display (run under xvfb-run)";
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const test::YcbScenes setup(ycb);
  const MeshLibrary& library = setup.library;
  const Head& head = setup.head;
  const Scene& base = setup.base;
  const PerceptionOptions options;
  int trials = 0, covered = 0, unreachable = 0;
  std::vector<double> durations, residuals;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const LoadedScene scene = RandomScene(base, library, 200 + seed);
    SceneRenderer renderer(scene, head);
    SimHead actuator(head.model, base.joints);
    SimCameras cameras(renderer, actuator);
    const FrameResult first = cameras.Grab();
    ASSERT_TRUE(first.ok) << first.error;
    const RenderedFrames before = cameras.LastRender();
    const auto& pl = before.cameras[Index(CameraId::kPeripheralLeft)];
    const PeripheralPerception p = PerceivePeripheral(pl.color, before.cameras[Index(CameraId::kPeripheralRight)].color,
                                                      HeadStereo(head, base.joints, false), options);
    for (const Hypothesis& h : p.hypotheses.hypotheses) {
      const uint16_t majority = test::MajorityId(
          pl.ids, h.points, [&](int i) { return p.cloud.stereo.matches[static_cast<size_t>(i)].left_px; });
      if (majority <= kIdBackground) continue;  // not an object
      actuator = SimHead(head.model, base.joints);
      const LookReport look = LookAtHypothesis(head, actuator, cameras, p.hypotheses, h.id);
      ++trials;
      if (!look.gaze.reachable) ++unreachable;
      if (!look.frames.ok) continue;
      durations.push_back(look.move.duration_s);
      residuals.push_back(look.gaze.max_residual_px);
      const RenderedFrames& after = cameras.LastRender();
      bool both = true;
      for (CameraId c : {CameraId::kFovealLeft, CameraId::kFovealRight}) {
        const auto& k = head.intrinsics[static_cast<size_t>(Index(c))];
        both = both && test::IdAt(after.cameras[static_cast<size_t>(Index(c))].ids, k.cx, k.cy) == majority;
      }
      covered += both;
      if (!both) {
        std::printf("[ miss ] scene %d hypothesis %d (%s, %zu points): centre shows %d / %d, majority %d\n",
                    static_cast<int>(200 + seed), h.id, SurfaceName(h.kind), h.points.size(),
                    test::IdAt(after.cameras[Index(CameraId::kFovealLeft)].ids, 319.5, 239.5),
                    test::IdAt(after.cameras[Index(CameraId::kFovealRight)].ids, 319.5, 239.5), majority);
      }
    }
  }
  std::sort(durations.begin(), durations.end());
  const double rate = static_cast<double>(covered) / std::max(1, trials);
  std::printf("[ measured ] majority object at both foveal centres: %d of %d saccades = %.1f %% (%d unreachable)\n",
              covered, trials, 100 * rate, unreachable);
  if (!durations.empty()) {
    std::printf("[ measured ] saccade duration by the velocity limits: median %.3f s, max %.3f s\n",
                durations[durations.size() / 2], durations.back());
  }
  EXPECT_GE(trials, 50);
  EXPECT_GE(rate, 0.95);
  EXPECT_EQ(unreachable, 0);
}

}  // namespace
}  // namespace saccade::sim
