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

/// A Middlebury stereo calibration (calib.txt of the 2014 data sets): rectified intrinsics of
/// cam0 and cam1 (same fy, cy; cx differs by doffs), the baseline in millimetres, the disparity
/// range. The stereo calibration built from it has R = I and T = (-baseline, 0, 0) in metres.
struct MiddleburyCalibration {
  StereoCalibration stereo;
  double doffs = 0;       ///< x-difference of the principal points, pixels
  double baseline_m = 0;  ///< metres
  int ndisp = 0;          ///< upper bound of the disparities
  /// Depth (metres) of a disparity d (pixels): baseline * f / (d + doffs).
  double Depth(double disparity) const;
};

MiddleburyCalibration ReadMiddleburyCalibration(const std::string& path);

/// True when the file is a Middlebury calib.txt (its first non-empty line is "cam0=...").
bool IsMiddleburyCalibration(const std::string& path);

/// Reads a stereo calibration in either format: OpenCV YAML/XML, or Middlebury calib.txt
/// (recognised by its "cam0=" line).
StereoCalibration ReadAnyStereoCalibration(const std::string& path);

}  // namespace saccade
