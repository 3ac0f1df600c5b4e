// The peripheral stage for one stereo pair (interest points, SIFT descriptors, epipolar matching,
// triangulation) beside OpenCV's plain SIFT detectAndCompute on the same two images, in the same
// run. Images: the Middlebury Adirondack pair (real data, SACCADE_DATA_DIR). The stage's counter
// `ratio_to_sift` is its time over the SIFT baseline's, measured in the same process.
#include <benchmark/benchmark.h>

#include <chrono>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/features/stereo_matcher.h"
#include "engine/hypotheses/change.h"
#include "engine/hypotheses/moved_segment.h"
#include "engine/hypotheses/parallax.h"
#include "engine/hypotheses/perception.h"
#include "engine/session/learning.h"
#include "engine/session/object_views.h"
#include "engine/util/data_dir.h"
#ifdef SACCADE_HAVE_SIM
#include "devices/sim/renderer.h"
#include "engine/util/timing.h"
#include "tests/support/aim.h"
#endif

namespace saccade {
namespace {

struct Pair {
  cv::Mat left, right, left_gray, right_gray;
  MiddleburyCalibration calib;
  std::string error;
  Pair() {
    const auto dir = FindData("middlebury/Adirondack");
    if (!dir) {
      error = "Middlebury data not found under " + DataDir();
      return;
    }
    left = cv::imread(*dir + "/im0.png");
    right = cv::imread(*dir + "/im1.png");
    cv::cvtColor(left, left_gray, cv::COLOR_BGR2GRAY);
    cv::cvtColor(right, right_gray, cv::COLOR_BGR2GRAY);
    calib = ReadMiddleburyCalibration(*dir + "/calib.txt");
  }
};

const Pair& Data() {
  static const Pair pair;
  return pair;
}

/// OpenCV's plain SIFT (detection and description) on both images of a pair, milliseconds.
double SiftOnPair(const cv::Mat& a, const cv::Mat& b) {
  auto sift = cv::SIFT::create();
  cv::Mat ga, gb, d;
  cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
  cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
  std::vector<cv::KeyPoint> k;
  const auto t0 = SteadyClock::now();
  sift->detectAndCompute(ga, cv::noArray(), k, d);
  sift->detectAndCompute(gb, cv::noArray(), k, d);
  return MsSince(t0);
}

void BM_OpenCvSiftDetectAndComputeOnThePair(benchmark::State& state) {
  const Pair& p = Data();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  auto sift = cv::SIFT::create();
  size_t n = 0;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> kl, kr;
    cv::Mat dl, dr;
    sift->detectAndCompute(p.left_gray, cv::noArray(), kl, dl);
    sift->detectAndCompute(p.right_gray, cv::noArray(), kr, dr);
    n = kl.size() + kr.size();
    benchmark::DoNotOptimize(dl.data);
  }
  state.counters["keypoints"] = static_cast<double>(n);
}

void BM_PeripheralStageOnThePair(benchmark::State& state) {
  const Pair& p = Data();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  const StereoGeometry g = StereoGeometry::FromCalibration(p.calib.stereo);
  StereoMatchOptions options;
  options.min_depth = 0.95 * p.calib.Depth(p.calib.ndisp);
  options.max_depth = 1.05 * p.calib.Depth(0);
  double features = 0, matching = 0, total = 0;
  size_t matches = 0;
  int64_t runs = 0;
  for (auto _ : state) {
    const auto t0 = SteadyClock::now();
    const FeatureSet fl = ExtractFeatures(p.left, {}), fr = ExtractFeatures(p.right, {});
    const StereoMatchReport r = MatchStereo(fl, fr, g, options);
    total += MsSince(t0);
    features += fl.detect_ms + fl.describe_ms + fr.detect_ms + fr.describe_ms;
    matching += r.ms;
    matches = r.matches.size();
    ++runs;
  }
  double sift = 0;
  for (int i = 0; i < 5; ++i) sift += SiftOnPair(p.left, p.right) / 5;
  state.counters["features_ms"] = features / static_cast<double>(runs);
  state.counters["matching_ms"] = matching / static_cast<double>(runs);
  state.counters["matches"] = static_cast<double>(matches);
  state.counters["sift_pair_ms"] = sift;
  state.counters["ratio_to_sift"] = total / static_cast<double>(runs) / sift;
}

BENCHMARK(BM_OpenCvSiftDetectAndComputeOnThePair)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PeripheralStageOnThePair)->Unit(benchmark::kMillisecond)->MinTime(2.0);

#ifdef SACCADE_HAVE_SIM
// The whole peripheral stage of the head, hypotheses included, on the peripheral pair of the
// simulated 5-object YCB scene (needs an X display and the YCB data), beside OpenCV's SIFT on
// the same two images.
struct SimPair {
  cv::Mat left, right, moved_left, moved_right;
  StereoGeometry geometry;
  // The foveal pair looking at the first object (the cracker box), for the parallax segment.
  cv::Mat foveal_left, foveal_right;
  cv::Mat foveal_moved_left;  ///< the left foveal view after the cracker box moved 6 cm, same posture
  StereoGeometry foveal;
  cv::Mat fixating_peripheral_left;  ///< the left peripheral view of the foveal pair's posture
  StereoGeometry fixating_periphery;
  Eigen::Vector3d fixation = Eigen::Vector3d::Zero();
  std::string error;
  SimPair() {
    if (!sim::HaveDisplay() || !FindData("ycb")) {
      error = "needs an X display and the YCB data";
      return;
    }
    Head head = LoadHead(DefaultHeadDirectory());
    const sim::LoadedScene scene = sim::LoadSceneFile(AssetsDir() + "/scenes/ycb_five.json", head.model);
    sim::SceneRenderer renderer(scene, head);
    const sim::RenderedFrames f = renderer.Render(scene.scene.joints, false);
    left = f.cameras[Index(CameraId::kPeripheralLeft)].color;
    right = f.cameras[Index(CameraId::kPeripheralRight)].color;
    // The same view after the first object moved 6 cm sideways (for the change detection).
    sim::LoadedScene moved = scene;
    moved.scene.objects[0].y += 0.06;
    renderer.UpdateObjectPoses(moved);
    const sim::RenderedFrames after_move = renderer.Render(scene.scene.joints, false);
    moved_left = after_move.cameras[Index(CameraId::kPeripheralLeft)].color;
    moved_right = after_move.cameras[Index(CameraId::kPeripheralRight)].color;
    head.world_from_base = scene.scene.WorldFromHeadBase();
    geometry = HeadStereo(head, scene.scene.joints, false);
    renderer.UpdateObjectPoses(scene);
    fixation = {scene.scene.objects[0].x, scene.scene.objects[0].y, 0.1};
    const JointState q = test::AimFovealAt(head, scene.scene.joints, fixation);
    const sim::RenderedFrames fov = renderer.Render(q, false);
    foveal_left = fov.cameras[Index(CameraId::kFovealLeft)].color;
    foveal_right = fov.cameras[Index(CameraId::kFovealRight)].color;
    foveal = HeadStereo(head, q, true);
    fixating_peripheral_left = fov.cameras[Index(CameraId::kPeripheralLeft)].color;
    fixating_periphery = HeadStereo(head, q, false);
    renderer.UpdateObjectPoses(moved);
    foveal_moved_left = renderer.Render(q, false).cameras[Index(CameraId::kFovealLeft)].color;
  }
};

const SimPair& Sim() {
  static const SimPair pair;
  return pair;
}

void BM_OpenCvSiftOnTheSimulatedPeripheralPair(benchmark::State& state) {
  const SimPair& p = Sim();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(SiftOnPair(p.left, p.right));
}

void BM_PeripheralStageWithHypothesesOnTheSimulatedPair(benchmark::State& state) {
  const SimPair& p = Sim();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  const PerceptionOptions options;
  double features = 0, matching = 0, hypotheses = 0, total = 0;
  size_t points = 0, count = 0;
  int64_t runs = 0;
  for (auto _ : state) {
    const PeripheralPerception r = PerceivePeripheral(p.left, p.right, p.geometry, options);
    features += r.cloud.left.detect_ms + r.cloud.left.describe_ms + r.cloud.right.detect_ms + r.cloud.right.describe_ms;
    matching += r.cloud.stereo.ms;
    hypotheses += r.hypotheses.ms;
    total += r.ms;
    points = r.cloud.stereo.matches.size();
    count = r.hypotheses.hypotheses.size();
    ++runs;
  }
  double sift = 0;
  for (int i = 0; i < 5; ++i) sift += SiftOnPair(p.left, p.right) / 5;
  const double n = static_cast<double>(runs);
  state.counters["features_ms"] = features / n;
  state.counters["matching_ms"] = matching / n;
  state.counters["hypotheses_ms"] = hypotheses / n;
  state.counters["points"] = static_cast<double>(points);
  state.counters["hypotheses"] = static_cast<double>(count);
  state.counters["sift_pair_ms"] = sift;
  state.counters["ratio_to_sift"] = total / n / sift;
}

// FindByMotion's own work besides the peripheral stage: the changed region and where it stands.
void BM_ChangedRegionOnTheSimulatedPeripheralView(benchmark::State& state) {
  const SimPair& p = Sim();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  const PlaneModel table;  // the simulated table top is z = 0
  int area = 0;
  for (auto _ : state) {
    const ChangedRegion region = LargestChange(p.left, p.moved_left, {});
    benchmark::DoNotOptimize(RegionOnTable(region, p.geometry, table));
    area = region.area;
  }
  state.counters["region_px"] = area;
}

// And, with show_where_it_arrived, the part of the change where the object arrived: both
// peripheral pairs against the table (plane plus parallax, on two threads), then the changed
// pixels that were the table and are no longer.
void BM_WhereTheShownObjectArrivedOnTheSimulatedPeripheralView(benchmark::State& state) {
  const SimPair& p = Sim();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  const PlaneModel table;
  const LearningOptions options;
  int area = 0;
  for (auto _ : state) {
    const ChangedRegion arrived = ArrivedInPair({p.left, p.right}, {p.moved_left, p.moved_right},
                                                ChangedPixels(p.left, p.moved_left, options.change), p.geometry, table,
                                                options.show_parallax, options.change);
    benchmark::DoNotOptimize(RegionOnTable(arrived, p.geometry, table));
    area = arrived.area;
  }
  state.counters["arrived_px"] = area;
}

// The object where the head looks, by plane plus parallax against the table (the foveal pair).
void BM_ParallaxSegmentOnTheSimulatedFovealPair(benchmark::State& state) {
  const SimPair& p = Sim();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  const PlaneModel table;
  int area = 0;
  for (auto _ : state) {
    const ParallaxSegment segment = SegmentAbovePlane(p.foveal_left, p.foveal_right, p.foveal, table, p.fixation, {});
    area = segment.area;
  }
  state.counters["segment_px"] = area;
}

// The part of that segment that moved when the box moved 6 cm (the changed pixels completed by
// colour): what a plain object's move adds to the segment it already has.
void BM_MovedPartOfTheSegmentOnTheSimulatedFovealView(benchmark::State& state) {
  const SimPair& p = Sim();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  const ParallaxSegment segment =
      SegmentAbovePlane(p.foveal_left, p.foveal_right, p.foveal, PlaneModel{}, p.fixation, {});
  if (!segment.found) {
    state.SkipWithError(("no segment: " + segment.reason).c_str());
    return;
  }
  MovedSegment moved;
  for (auto _ : state) moved = MovedPartOfSegment(segment.mask, p.foveal_left, p.foveal_moved_left, {});
  state.counters["segment_px"] = segment.area;
  state.counters["moved_px"] = moved.area;
  state.counters["changed_share"] = moved.moved;
}

// That moved part carried into the left peripheral image and described there (a grid of SIFT
// features and its hue): the peripheral view of a plain object's move (peripheral_segments).
void BM_MovedPartCarriedIntoThePeripheralView(benchmark::State& state) {
  const SimPair& p = Sim();
  if (!p.error.empty()) {
    state.SkipWithError(p.error.c_str());
    return;
  }
  const PlaneModel table;
  const ParallaxSegment segment = SegmentAbovePlane(p.foveal_left, p.foveal_right, p.foveal, table, p.fixation, {});
  const MovedSegment moved =
      segment.found ? MovedPartOfSegment(segment.mask, p.foveal_left, p.foveal_moved_left, {}) : MovedSegment{};
  if (!moved.found) {
    state.SkipWithError("no moved part of the segment");
    return;
  }
  const LearningOptions options;
  int carried_px = 0, points = 0;
  for (auto _ : state) {
    const cv::Mat carried = CarryMask(moved.mask, p.foveal, p.fixating_periphery, table.normal, p.fixation);
    const LearnedView view = MaskView(p.fixating_peripheral_left, carried, p.fixating_periphery, table, p.fixation,
                                      Isometry3d::Identity(), 1, options.peripheral_segment_grid, options.hue);
    carried_px = cv::countNonZero(carried);
    points = view.descriptors.rows;
  }
  state.counters["moved_px"] = moved.area;
  state.counters["carried_px"] = carried_px;
  state.counters["grid_points"] = points;
}

BENCHMARK(BM_ParallaxSegmentOnTheSimulatedFovealPair)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_MovedPartCarriedIntoThePeripheralView)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_MovedPartOfTheSegmentOnTheSimulatedFovealView)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_ChangedRegionOnTheSimulatedPeripheralView)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_WhereTheShownObjectArrivedOnTheSimulatedPeripheralView)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_OpenCvSiftOnTheSimulatedPeripheralPair)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PeripheralStageWithHypothesesOnTheSimulatedPair)->Unit(benchmark::kMillisecond)->MinTime(2.0);
#endif

}  // namespace
}  // namespace saccade

BENCHMARK_MAIN();
