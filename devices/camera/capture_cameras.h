#pragma once
// Real cameras (FrameSource): four cameras, or two stereo cameras whose frames hold the left and
// the right image side by side, or a mix (OpenCV VideoCapture: V4L2 devices by path or index, or
// a video file or image sequence); each stream is read on its own thread into a short buffer of
// timestamped frames. A grab takes, for every camera, the frame captured after the request that
// is nearest in time to the others' (within a tolerance), with the head's joint state at the
// request: the frames come from one instant and one posture. A camera that stops delivering
// frames (unplugged, stalled) makes the grab fail with its name after a timeout; its thread
// opens it again every so often, so the grabs succeed again once it is back.

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/session/ports.h"

namespace saccade {

/// One camera's frames, read one after the other (blocking).
class CameraStream {
 public:
  virtual ~CameraStream() = default;
  virtual std::string Name() const = 0;  ///< what it is, for messages ("/dev/video2")
  /// (Re)opens the device; false with why when it cannot.
  virtual bool Open(std::string* why) = 0;
  /// The next frame (BGR); false when the device gave none (it is then closed and opened again).
  virtual bool Read(cv::Mat* image) = 0;
  virtual void Close() = 0;
};

/// How a VideoCapture stream is opened.
struct CaptureDevice {
  std::string device;         ///< "/dev/video0", "0" (an index), or a video file / image sequence ("dir/%06d.png")
  int width = 0, height = 0;  ///< 0: the device's default
  double fps = 0;             ///< 0: the device's default
};

/// A VideoCapture stream: V4L2 for a /dev path or an index, OpenCV's own choice for files.
std::unique_ptr<CameraStream> MakeVideoCaptureStream(const CaptureDevice& device);

struct CaptureOptions {
  double sync_tolerance_s = 0.02;  ///< the four frames of a grab are at most this far from one another
  double frame_timeout_s = 1.0;    ///< a camera with no frame for this long fails the grab
  double settle_s = 0.0;           ///< frames this soon after the request are not taken (motion blur)
  double reopen_s = 0.5;           ///< a failed camera is opened again this often
  int buffer = 8;                  ///< frames kept per camera
  void Check() const;
};

/// One stream and the camera(s) it gives: one camera, or a stereo pair side by side (the left
/// half of each frame is `cameras[0]`, the right half `cameras[1]`).
struct CaptureSource {
  std::unique_ptr<CameraStream> stream;
  std::vector<CameraId> cameras;
};

class CaptureCameras : public FrameSource {
 public:
  /// Starts a reader per source; together the sources must give each of the four cameras once.
  /// `joints` gives the head's state at a grab. Throws std::runtime_error naming a camera that
  /// cannot be opened at all, std::invalid_argument when the sources do not give the four.
  CaptureCameras(std::vector<CaptureSource> sources, std::function<JointState()> joints, CaptureOptions options = {});
  /// Four single cameras, indexed by CameraId.
  CaptureCameras(std::array<std::unique_ptr<CameraStream>, kNumCameras> streams, std::function<JointState()> joints,
                 CaptureOptions options = {});
  ~CaptureCameras() override;
  CaptureCameras(const CaptureCameras&) = delete;
  CaptureCameras& operator=(const CaptureCameras&) = delete;
  FrameResult Grab() override;
  /// One line per camera: its name, frames read, and its state.
  std::string Describe() const;

 private:
  struct Reader;
  std::vector<std::unique_ptr<Reader>> readers_;
  std::function<JointState()> joints_;
  CaptureOptions options_;
};

}  // namespace saccade
