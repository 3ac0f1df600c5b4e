#pragma once
// A real head as the session's ports, from a device file: the Pololu Maestro head controller
// over libusb and the four cameras through VideoCapture, with the head description the file
// names. And what is connected (`saccade devices list`).

#include <memory>
#include <string>
#include <vector>

#include "devices/camera/capture_cameras.h"
#include "devices/head/maestro_head.h"
#include "devices/real/device_file.h"

namespace saccade {

class RealDevices {
 public:
  /// Opens everything the file names; throws std::runtime_error with the file or device and the
  /// problem (a malformed file, no controller, permission denied, a camera that does not open).
  /// `bus`: the USB bus (the tests' fakes); null: libusb.
  explicit RealDevices(const std::string& device_file, std::unique_ptr<UsbBus> bus = nullptr);
  ~RealDevices();
  const DeviceFile& file() const { return file_; }
  const Head& head() const { return head_; }
  HeadActuator& actuator() { return *actuator_; }
  FrameSource& cameras() { return *cameras_; }
  std::string Describe() const;

 private:
  DeviceFile file_;
  Head head_;
  std::unique_ptr<UsbBus> bus_;
  std::unique_ptr<MaestroHead> actuator_;
  std::unique_ptr<CaptureCameras> cameras_;
};

struct ConnectedController {
  UsbDeviceInfo usb;
  std::string model;  ///< "Mini Maestro 12"
  std::string note;   ///< "" or why it cannot be used (permission denied: how to fix it)
};
struct ConnectedCamera {
  std::string device;  ///< /dev/videoN
  std::string name;    ///< what the driver calls it
};
struct DeviceListing {
  std::vector<ConnectedController> controllers;
  std::vector<ConnectedCamera> cameras;
  std::string usb_error;  ///< "" or why the USB bus could not be listed
};

/// The head controllers on `bus` (null: libusb) and the V4L2 cameras under `video_dir`
/// (/sys/class/video4linux).
DeviceListing ListDevices(UsbBus* bus = nullptr, const std::string& video_dir = "/sys/class/video4linux");

}  // namespace saccade
