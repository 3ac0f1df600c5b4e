#include "devices/camera/capture_cameras.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <thread>

namespace saccade {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point t) { return std::chrono::duration<double>(t.time_since_epoch()).count(); }

class VideoCaptureStream : public CameraStream {
 public:
  explicit VideoCaptureStream(CaptureDevice d) : d_(std::move(d)) {}
  std::string Name() const override { return d_.device; }
  bool Open(std::string* why) override {
    cap_.release();
    bool index = !d_.device.empty() && d_.device.find_first_not_of("0123456789") == std::string::npos;
    bool opened = false;
    if (index)
      opened = cap_.open(std::stoi(d_.device), cv::CAP_V4L2);
    else if (d_.device.rfind("/dev/", 0) == 0)
      opened = cap_.open(d_.device, cv::CAP_V4L2);
    else  // (not CAP_ANY: its camera backends, gphoto2 among them, probe the USB bus at every open)
      opened = cap_.open(d_.device, d_.device.find('%') != std::string::npos ? cv::CAP_IMAGES : cv::CAP_FFMPEG);
    if (!opened) {
      *why =
          "cannot open " + d_.device +
          (d_.device.rfind("/dev/", 0) == 0 || index ? " (is the camera plugged in? is the user in the 'video' group?)"
                                                     : " (no such video file or image sequence)");
      return false;
    }
    if (d_.width > 0) cap_.set(cv::CAP_PROP_FRAME_WIDTH, d_.width);
    if (d_.height > 0) cap_.set(cv::CAP_PROP_FRAME_HEIGHT, d_.height);
    if (d_.fps > 0) cap_.set(cv::CAP_PROP_FPS, d_.fps);
    return true;
  }
  bool Read(cv::Mat* image) override {
    if (!cap_.isOpened() || !cap_.read(*image) || image->empty()) return false;
    if (image->channels() == 1) cv::cvtColor(*image, *image, cv::COLOR_GRAY2BGR);
    if (d_.width > 0 && d_.height > 0 && (image->cols != d_.width || image->rows != d_.height)) {
      spdlog::warn("{}: frames are {}x{}, not the {}x{} asked for", d_.device, image->cols, image->rows, d_.width,
                   d_.height);
      d_.width = image->cols;  // (said once)
      d_.height = image->rows;
    }
    return true;
  }
  void Close() override { cap_.release(); }

 private:
  CaptureDevice d_;
  cv::VideoCapture cap_;
};

}  // namespace

std::unique_ptr<CameraStream> MakeVideoCaptureStream(const CaptureDevice& device) {
  return std::make_unique<VideoCaptureStream>(device);
}

void CaptureOptions::Check() const {
  if (!(sync_tolerance_s > 0)) throw std::invalid_argument("cameras: sync_tolerance_s must be > 0");
  if (!(frame_timeout_s > 0)) throw std::invalid_argument("cameras: frame_timeout_s must be > 0");
  if (!(settle_s >= 0)) throw std::invalid_argument("cameras: settle_s must be >= 0");
  if (!(reopen_s > 0)) throw std::invalid_argument("cameras: reopen_s must be > 0");
  if (buffer < 2) throw std::invalid_argument("cameras: buffer must be >= 2");
}

struct CaptureCameras::Reader {
  struct Frame {
    cv::Mat image;
    double t = 0;
  };
  std::unique_ptr<CameraStream> stream;
  std::vector<CameraId> cameras;  // one, or a side-by-side pair
  std::string camera;             // "peripheral_left", or "peripheral_left+peripheral_right"
  int buffer = 8;
  double reopen_s = 0.5;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<Frame> frames;
  std::string error;  // the last failure, "" while frames come
  long count = 0;
  std::atomic<bool> stop{false};
  std::thread thread;

  void Run() {
    bool open = true;  // opened by the constructor
    while (!stop) {
      if (!open) {
        std::string why;
        open = stream->Open(&why);
        if (!open) {
          Fail(why);
          Sleep(reopen_s);
          continue;
        }
        spdlog::info("camera {} ({}) is back", camera, stream->Name());
      }
      cv::Mat image;
      if (!stream->Read(&image)) {
        stream->Close();
        open = false;
        Fail("gave no frame (unplugged or stalled)");
        Sleep(reopen_s);
        continue;
      }
      std::lock_guard lock(mutex);
      frames.push_back({std::move(image), Seconds(Clock::now())});
      while (static_cast<int>(frames.size()) > buffer) frames.pop_front();
      error.clear();
      ++count;
      cv.notify_all();
    }
  }
  void Fail(const std::string& why) {
    std::lock_guard lock(mutex);
    if (error != why) spdlog::warn("camera {} ({}): {}", camera, stream->Name(), why);
    error = why;
    cv.notify_all();
  }
  void Sleep(double s) {
    std::unique_lock lock(mutex);
    cv.wait_for(lock, std::chrono::duration<double>(s), [&] { return stop.load(); });
  }
};

namespace {
std::vector<CaptureSource> Singles(std::array<std::unique_ptr<CameraStream>, kNumCameras> streams) {
  std::vector<CaptureSource> out;
  for (int c = 0; c < kNumCameras; ++c)
    out.push_back({std::move(streams[static_cast<size_t>(c)]), {static_cast<CameraId>(c)}});
  return out;
}
}  // namespace

CaptureCameras::CaptureCameras(std::array<std::unique_ptr<CameraStream>, kNumCameras> streams,
                               std::function<JointState()> joints, CaptureOptions options)
    : CaptureCameras(Singles(std::move(streams)), std::move(joints), options) {}

CaptureCameras::CaptureCameras(std::vector<CaptureSource> sources, std::function<JointState()> joints,
                               CaptureOptions options)
    : joints_(std::move(joints)), options_(options) {
  options_.Check();
  std::array<int, kNumCameras> given{};
  for (const CaptureSource& source : sources) {
    if (source.cameras.empty() || source.cameras.size() > 2)
      throw std::invalid_argument("cameras: a stream gives one camera or a side-by-side pair");
    for (CameraId c : source.cameras) ++given[static_cast<size_t>(Index(c))];
  }
  for (CameraId c : kAllCameras)
    if (given[static_cast<size_t>(Index(c))] != 1)
      throw std::invalid_argument("cameras: " + CameraName(c) +
                                  (given[static_cast<size_t>(Index(c))] ? " is given twice" : " has no device"));
  for (CaptureSource& source : sources) {
    std::string camera;
    for (CameraId c : source.cameras) camera += (camera.empty() ? "" : "+") + CameraName(c);
    if (!source.stream) throw std::invalid_argument("cameras: no device for " + camera);
    std::string why;
    if (!source.stream->Open(&why)) throw std::runtime_error("camera " + camera + ": " + why);
    auto r = std::make_unique<Reader>();
    r->stream = std::move(source.stream);
    r->cameras = source.cameras;
    r->camera = camera;
    r->buffer = options_.buffer;
    r->reopen_s = options_.reopen_s;
    readers_.push_back(std::move(r));
  }
  for (auto& r : readers_) r->thread = std::thread([p = r.get()] { p->Run(); });
}

CaptureCameras::~CaptureCameras() {
  for (auto& r : readers_) {
    if (!r) continue;
    {
      std::lock_guard lock(r->mutex);
      r->stop = true;
    }
    r->cv.notify_all();
  }
  for (auto& r : readers_)
    if (r && r->thread.joinable()) r->thread.join();
}

std::string CaptureCameras::Describe() const {
  std::string out;
  for (const auto& r : readers_) {
    std::lock_guard lock(r->mutex);
    out += r->camera + ": " + r->stream->Name() + ", " + std::to_string(r->count) + " frames" +
           (r->error.empty() ? "" : ", " + r->error) + "\n";
  }
  return out;
}

FrameResult CaptureCameras::Grab() {
  FrameResult result;
  const double request = Seconds(Clock::now()) + options_.settle_s;
  const JointState joints = joints_();
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options_.settle_s + options_.frame_timeout_s));
  // Each camera's frames since the request; the grab's instant is the latest of their first
  // frames, and each camera gives its frame nearest that instant.
  for (;;) {
    const size_t n = readers_.size();
    std::vector<std::vector<Reader::Frame>> since(n);
    int missing = -1;
    for (size_t c = 0; c < n; ++c) {
      Reader& r = *readers_[c];
      std::unique_lock lock(r.mutex);
      for (const auto& f : r.frames)
        if (f.t >= request) since[c].push_back(f);
      if (since[c].empty() && missing < 0) missing = static_cast<int>(c);
    }
    if (missing < 0) {
      double instant = 0;
      for (const auto& f : since) instant = std::max(instant, f.front().t);
      std::vector<const Reader::Frame*> best(n);
      double spread = 0;
      for (size_t c = 0; c < n; ++c) {
        best[c] = &since[c].front();
        for (const auto& f : since[c])
          if (std::abs(f.t - instant) < std::abs(best[c]->t - instant)) best[c] = &f;
        spread = std::max(spread, std::abs(best[c]->t - instant));
      }
      if (spread <= options_.sync_tolerance_s) {
        for (size_t c = 0; c < n; ++c) {
          const cv::Mat& image = best[c]->image;
          const std::vector<CameraId>& cams = readers_[c]->cameras;
          if (cams.size() == 1) {
            result.frames.images[static_cast<size_t>(Index(cams[0]))] = image;
          } else {  // a stereo camera: left half, right half
            const int half = image.cols / 2;
            result.frames.images[static_cast<size_t>(Index(cams[0]))] = image(cv::Rect(0, 0, half, image.rows)).clone();
            result.frames.images[static_cast<size_t>(Index(cams[1]))] =
                image(cv::Rect(half, 0, half, image.rows)).clone();
          }
        }
        result.ok = true;
        result.frames.joints = joints;
        result.frames.timestamp_s = instant;
        return result;
      }
      // (not in step yet: wait for the next frames)
    }
    if (Clock::now() > deadline) {
      if (missing >= 0) {
        Reader& r = *readers_[static_cast<size_t>(missing)];
        std::lock_guard lock(r.mutex);
        char text[64];
        std::snprintf(text, sizeof text, "%.1f s", options_.frame_timeout_s);
        result.error = "camera " + r.camera + " (" + r.stream->Name() + ") delivered no frame in " + text +
                       (r.error.empty() ? "" : ": " + r.error);
      } else {  // every camera gave frames, never within the tolerance of one another
        char text[160];
        std::snprintf(text, sizeof text,
                      "the four cameras' frames could not be matched within %.0f ms of one another in %.1f s (are "
                      "they running at the same rate?)",
                      1000 * options_.sync_tolerance_s, options_.frame_timeout_s);
        result.error = text;
      }
      return result;
    }
    // Wait for any camera's next frame.
    Reader& r = *readers_[static_cast<size_t>(missing >= 0 ? missing : 0)];
    std::unique_lock lock(r.mutex);
    r.cv.wait_for(lock, std::chrono::milliseconds(5));
  }
}

}  // namespace saccade
