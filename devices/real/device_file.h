#pragma once
// The device file (JSON) that describes a real head: its four cameras, its head controller and
// its description (URDF + calibration). Paths in it are relative to the file.
//
// {
//   "format": "saccade-devices", "version": 1,
//   "head_description": "head",                 (optional: a folder with head.urdf and the four
//                                                 cameras' calibration; default: the shipped one)
//   "base_pose": {"position": [0, 0, 0.38], "yaw": 0},   (optional: where the head stands)
//   "cameras": {
//     "peripheral_left":  {"device": "/dev/video0", "width": 640, "height": 480, "fps": 30,
//                          "calibration": "peripheral_left.yml"},   (optional: overrides the
//                                                                     description's)
//     "peripheral_right": {...}, "foveal_left": {...}, "foveal_right": {...}
//     (or a stereo camera for a pair, its frames the left and right image side by side:
//      "foveal": {"device": "/dev/video4", "layout": "side_by_side", "width": 1280, "height": 480,
//                 "calibration_left": "...", "calibration_right": "..."})
//   },
//   "sync": {"tolerance_ms": 20, "timeout_ms": 1000, "settle_ms": 0},          (optional)
//   "head": {
//     "controller": "pololu-maestro", "serial": "00123456",      (serial optional)
//     "move_timeout_ms": 3000, "poll_ms": 10,                     (optional)
//     "joints": {
//       "neck_pitch": {"channel": 0, "neutral_us": 1500, "us_per_radian": 636.6,
//                      "min_us": 992, "max_us": 2000, "acceleration": 0},
//       ...                       (a joint not listed has no servo: it stays at its "fixed" angle, 0)
//     }
//   }
// }

#include <array>
#include <string>
#include <vector>

#include "devices/camera/capture_cameras.h"
#include "devices/head/maestro_head.h"
#include "engine/geometry/rigid.h"

namespace saccade {

/// One camera device: a camera, or a stereo pair side by side (cameras = {left, right}).
struct DeviceCamera {
  CaptureDevice device;
  std::vector<CameraId> cameras;
};

struct DeviceFile {
  std::string path;
  std::string head_description;                      ///< absolute; "" for the shipped one
  std::array<std::string, kNumCameras> calibration;  ///< absolute; "" for the description's
  std::vector<DeviceCamera> streams;                 ///< together they give each camera once
  CaptureOptions capture;
  std::string controller = "pololu-maestro";
  MaestroOptions maestro;
  Isometry3d world_from_base = Isometry3d::Identity();
};

/// Reads and checks a device file; throws std::runtime_error "FILE: what is wrong" (a missing
/// file, bad JSON, a missing camera, an unknown joint or controller, a value out of range).
DeviceFile ReadDeviceFile(const std::string& path);

/// The head a device file describes: its description, with the cameras' own calibration files
/// and where it stands. Throws naming the file that is wrong, and when a camera's resolution in
/// the device file is not its calibration's.
Head LoadDeviceHead(const DeviceFile& file);

}  // namespace saccade
