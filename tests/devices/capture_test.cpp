// The real cameras' frame source: four streams synchronised to the nearest frame, a camera that
// stops delivering frames and comes back, and VideoCapture on real files.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "devices/camera/capture_cameras.h"

namespace saccade {
namespace {

/// Frames at `period_ms`, each stamped in its pixels with its number; it delivers nothing while
/// `stalled`, and fails its reads while `unplugged` (and cannot be opened again until it is back).
struct FakeStream : CameraStream {
  std::string name;
  int period_ms;
  int delay_ms;  // before its first frame: the cameras are not in step
  std::shared_ptr<std::atomic<bool>> unplugged = std::make_shared<std::atomic<bool>>(false);
  std::shared_ptr<std::atomic<int>> frames = std::make_shared<std::atomic<int>>(0);
  FakeStream(std::string n, int period, int delay) : name(std::move(n)), period_ms(period), delay_ms(delay) {}
  std::string Name() const override { return name; }
  bool Open(std::string* why) override {
    if (*unplugged) *why = name + " is not there";
    return !*unplugged;
  }
  bool Read(cv::Mat* image) override {
    if (delay_ms > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      delay_ms = 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
    if (*unplugged) return false;
    *image = cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(++*frames % 256));
    return true;
  }
  void Close() override {}
};

struct Rig {
  std::array<std::unique_ptr<CameraStream>, kNumCameras> streams;
  std::array<FakeStream*, kNumCameras> fakes{};
  JointState joints = {0.1, 0, 0, 0, 0, 0, 0};
  explicit Rig(int period = 10) {
    for (int c = 0; c < kNumCameras; ++c) {
      auto s = std::make_unique<FakeStream>("/dev/video" + std::to_string(c), period, 3 * c);
      fakes[static_cast<size_t>(c)] = s.get();
      streams[static_cast<size_t>(c)] = std::move(s);
    }
  }
};

TEST(CaptureCameras, AGrabTakesFourFramesFromOneInstantAfterTheRequest) {
  Rig rig;
  CaptureOptions options;
  options.sync_tolerance_s = 0.008;
  JointState joints = rig.joints;
  CaptureCameras cameras(
      std::move(rig.streams), [&] { return joints; }, options);
  for (int i = 0; i < 5; ++i) {
    const auto before = std::chrono::steady_clock::now();
    const FrameResult r = cameras.Grab();
    ASSERT_TRUE(r.ok) << r.error;
    for (const auto& image : r.frames.images) ASSERT_FALSE(image.empty());
    EXPECT_EQ(r.frames.joints, joints) << "the joint state at the request goes with the frames";
    EXPECT_GE(r.frames.timestamp_s, std::chrono::duration<double>(before.time_since_epoch()).count())
        << "no frame from before the request";
    joints[0] += 0.1;
  }
}

TEST(CaptureCameras, ACameraThatStopsFailsTheGrabWithItsNameAndComesBack) {
  Rig rig;
  FakeStream* foveal_left = rig.fakes[static_cast<size_t>(Index(CameraId::kFovealLeft))];
  auto unplugged = foveal_left->unplugged;
  CaptureOptions options;
  options.frame_timeout_s = 0.2;
  options.reopen_s = 0.02;
  CaptureCameras cameras(
      std::move(rig.streams), [&] { return rig.joints; }, options);
  ASSERT_TRUE(cameras.Grab().ok);
  *unplugged = true;
  const FrameResult r = cameras.Grab();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("foveal_left (/dev/video2)"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("no frame"), std::string::npos) << r.error;
  *unplugged = false;
  const FrameResult back = cameras.Grab();
  EXPECT_TRUE(back.ok) << back.error;
}

TEST(CaptureCameras, CamerasThatCannotBeMatchedInTimeAreReported) {
  // All four deliver, at 20 ms, but one is 10 ms out of step with the others: never within 2 ms.
  Rig rig(20);
  for (int c = 0; c < kNumCameras; ++c) rig.fakes[static_cast<size_t>(c)]->delay_ms = c == 1 ? 10 : 0;
  CaptureOptions options;
  options.frame_timeout_s = 0.15;
  options.sync_tolerance_s = 0.002;
  CaptureCameras cameras(
      std::move(rig.streams), [&] { return rig.joints; }, options);
  const FrameResult r = cameras.Grab();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("could not be matched within 2 ms"), std::string::npos) << r.error;
  for (const auto& image : r.frames.images) EXPECT_TRUE(image.empty()) << "a failed grab gives no images";
}

TEST(CaptureCameras, ACameraThatCannotBeOpenedIsNamed) {
  Rig rig;
  *rig.fakes[3]->unplugged = true;
  try {
    CaptureCameras cameras(std::move(rig.streams), [&] { return rig.joints; });
    FAIL() << "opened without its fourth camera";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("foveal_right"), std::string::npos) << e.what();
  }
}

/// A stereo camera: each frame is the left image (grey 10) and the right one (grey 200) side by side.
struct SideBySide : FakeStream {
  SideBySide() : FakeStream("/dev/video8", 10, 0) {}
  bool Read(cv::Mat* image) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
    *image = cv::Mat(4, 16, CV_8UC3, cv::Scalar::all(10));
    (*image)(cv::Rect(8, 0, 8, 4)).setTo(cv::Scalar::all(200));
    return true;
  }
};

TEST(CaptureCameras, AStereoCamerasFrameIsSplitIntoItsPair) {
  Rig rig;
  std::vector<CaptureSource> sources;
  sources.push_back({std::move(rig.streams[0]), {CameraId::kPeripheralLeft}});
  sources.push_back({std::move(rig.streams[1]), {CameraId::kPeripheralRight}});
  sources.push_back({std::make_unique<SideBySide>(), {CameraId::kFovealLeft, CameraId::kFovealRight}});
  CaptureCameras cameras(std::move(sources), [&] { return rig.joints; });
  const FrameResult r = cameras.Grab();
  ASSERT_TRUE(r.ok) << r.error;
  const cv::Mat& left = r.frames.images[static_cast<size_t>(Index(CameraId::kFovealLeft))];
  const cv::Mat& right = r.frames.images[static_cast<size_t>(Index(CameraId::kFovealRight))];
  ASSERT_EQ(left.size(), cv::Size(8, 4));
  ASSERT_EQ(right.size(), cv::Size(8, 4));
  EXPECT_EQ(left.at<cv::Vec3b>(2, 7), cv::Vec3b(10, 10, 10));
  EXPECT_EQ(right.at<cv::Vec3b>(2, 0), cv::Vec3b(200, 200, 200));
  // The sources must give each camera once.
  std::vector<CaptureSource> three;
  three.push_back({std::make_unique<SideBySide>(), {CameraId::kFovealLeft, CameraId::kFovealRight}});
  EXPECT_THROW(CaptureCameras(std::move(three), [&] { return rig.joints; }), std::invalid_argument);
}

TEST(CaptureCameras, VideoCaptureReadsAnImageSequenceAndReportsItsEnd) {
  // The VideoCapture path on real files: an image sequence of three frames for each camera.
  const std::string dir = ::testing::TempDir() + "/saccade_capture_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::array<std::unique_ptr<CameraStream>, kNumCameras> streams;
  for (int c = 0; c < kNumCameras; ++c) {
    for (int i = 0; i < 3; ++i) {
      cv::Mat image(48, 64, CV_8UC3, cv::Scalar(40 * c, 10 * i, 200));
      cv::imwrite(dir + "/cam" + std::to_string(c) + "_" + std::to_string(i) + ".png", image);
    }
    streams[static_cast<size_t>(c)] = MakeVideoCaptureStream({dir + "/cam" + std::to_string(c) + "_%d.png", 64, 48, 0});
  }
  {
    // The stream alone: the three images, in order, then the end.
    auto one = MakeVideoCaptureStream({dir + "/cam1_%d.png", 0, 0, 0});
    std::string error;
    ASSERT_TRUE(one->Open(&error)) << error;
    for (int i = 0; i < 3; ++i) {
      cv::Mat image;
      ASSERT_TRUE(one->Read(&image)) << i;
      ASSERT_EQ(image.size(), cv::Size(64, 48));
      EXPECT_EQ(image.at<cv::Vec3b>(10, 10), cv::Vec3b(40, static_cast<uchar>(10 * i), 200)) << i;
    }
    cv::Mat end;
    EXPECT_FALSE(one->Read(&end));
  }
  std::unique_ptr<CameraStream> missing = MakeVideoCaptureStream({dir + "/none_%d.png", 0, 0, 0});
  std::string why;
  EXPECT_FALSE(missing->Open(&why));
  EXPECT_NE(why.find("none_%d.png"), std::string::npos) << why;
  CaptureOptions options;
  options.frame_timeout_s = 0.3;
  options.sync_tolerance_s = 1.0;  // files are read as fast as they can be
  options.reopen_s = 10;           // (a sequence that ended is not opened again during the test)
  JointState joints{};
  CaptureCameras cameras(
      std::move(streams), [&] { return joints; }, options);
  // The readers read the three files at once; a grab takes frames after its request, and there
  // are none: the sequence has ended, as a camera that stopped.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const FrameResult r = cameras.Grab();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("delivered no frame"), std::string::npos) << r.error;
  EXPECT_NE(cameras.Describe().find("3 frames"), std::string::npos) << cameras.Describe();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace saccade
