// Real devices without hardware: the head controller's cost of one move over a fake USB bus
// (the commands encoded, the positions decoded; the servos arrive at once), and the latency of a
// synchronised grab from four free-running 30 fps cameras (640x480) that are out of step with one
// another: a grab takes frames captured after its request, so it costs between one and two frame
// periods (33-67 ms); the target is <= 2 periods.
#include <benchmark/benchmark.h>

#include <chrono>
#include <thread>

#include "devices/camera/capture_cameras.h"
#include "devices/head/maestro_head.h"
#include "tests/devices/fake_maestro.h"

namespace saccade {
namespace {

void BM_MaestroMoveOverAFakeBus(benchmark::State& state) {
  const Head head = LoadHead(DefaultHeadDirectory());
  auto device = std::make_shared<fake::MaestroState>();
  for (auto& servo : device->servos) servo.position = servo.target = 6000;
  fake::FakeBus bus(device);
  MaestroOptions options;
  for (int j = 0; j < kNumJoints; ++j) options.joints[static_cast<size_t>(j)].channel = j;
  options.poll = std::chrono::milliseconds(0);
  MaestroHead maestro(bus, head.model, options);
  JointState a{}, b = {0.1, 0.05, -0.1, 0.1, 0.05, -0.1, 0.1};
  bool flip = false;
  for (auto _ : state) {
    // (The fake's servos move at the set speed per read: set none, so that they arrive at once.)
    for (auto& servo : device->servos) servo.speed = 0;
    device->log.clear();
    const HeadMoveResult r = maestro.MoveTo(flip ? a : b);
    flip = !flip;
    if (!r.ok) state.SkipWithError(r.error.c_str());
  }
}
BENCHMARK(BM_MaestroMoveOverAFakeBus)->Unit(benchmark::kMicrosecond);

/// A camera at a steady rate: frames at phase + k x period.
struct PacedStream : CameraStream {
  std::string name;
  double period_s, phase_s;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  long k = 0;
  cv::Mat image = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
  PacedStream(std::string n, double period, double phase) : name(std::move(n)), period_s(period), phase_s(phase) {}
  std::string Name() const override { return name; }
  bool Open(std::string*) override { return true; }
  bool Read(cv::Mat* out) override {
    std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                              std::chrono::duration<double>(phase_s + period_s * ++k)));
    image.copyTo(*out);
    return true;
  }
  void Close() override {}
};

void BM_SynchronisedGrabOfFour30FpsCameras(benchmark::State& state) {
  std::array<std::unique_ptr<CameraStream>, kNumCameras> streams;
  const double period = 1.0 / 30;
  for (int c = 0; c < kNumCameras; ++c)  // out of step by up to 6 ms (a tolerance of 20 ms)
    streams[static_cast<size_t>(c)] = std::make_unique<PacedStream>("paced" + std::to_string(c), period, 0.002 * c);
  CaptureCameras cameras(std::move(streams), [] { return JointState{}; });
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const FrameResult r = cameras.Grab();
    if (!r.ok) state.SkipWithError(r.error.c_str());
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.counters["frame_periods"] = s / static_cast<double>(state.iterations()) / period;  // target <= 2
}
BENCHMARK(BM_SynchronisedGrabOfFour30FpsCameras)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(30);

}  // namespace
}  // namespace saccade

BENCHMARK_MAIN();
