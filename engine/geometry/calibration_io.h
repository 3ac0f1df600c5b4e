#pragma once
// Camera and stereo calibration files in OpenCV FileStorage format (YAML or XML), with the field
// names OpenCV's own tools write, so that a calibration made with OpenCV drops in:
//   single camera:  image_width, image_height, camera_matrix (3x3), distortion_coefficients (1xN)
//   stereo pair:    image_width, image_height, M1, D1, M2, D2 (intrinsics of left and right),
//                   R, T (x_right = R x_left + T, metres), as cv::stereoCalibrate returns them.
// Every reader throws CalibrationError naming the file, the field and the problem.

#include <stdexcept>
#include <string>

#include "engine/geometry/camera.h"
#include "engine/geometry/rigid.h"

namespace saccade {

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Calibration of a stereo pair: both cameras' intrinsics and the pose of the right camera in the
/// left camera's frame (OpenCV convention: right_from_left maps left-camera points to the right).
struct StereoCalibration {
  CameraIntrinsics left;
  CameraIntrinsics right;
  Isometry3d right_from_left = Isometry3d::Identity();
  /// Optional: RMS reprojection error of the calibration that produced it (negative if unknown).
  double rms_reprojection_error = -1.0;
};

CameraIntrinsics ReadCameraCalibration(const std::string& path);
void WriteCameraCalibration(const std::string& path, const CameraIntrinsics& intrinsics);

StereoCalibration ReadStereoCalibration(const std::string& path);
void WriteStereoCalibration(const std::string& path, const StereoCalibration& calibration);

}  // namespace saccade
