#pragma once
// Pinhole camera with OpenCV's lens distortion model.
//
// Pixel coordinates follow OpenCV: the centre of the top-left pixel is (0, 0), x to the right,
// y down. The camera frame is OpenCV's optical frame: x right, y down, z along the optical axis.
// Distortion coefficients are OpenCV's (k1, k2, p1, p2[, k3[, k4, k5, k6]]), as written by
// cv::calibrateCamera; projection here reproduces cv::projectPoints, and back-projection inverts
// it by Newton's method to well below a thousandth of a pixel.

#include <Eigen/Core>
#include <Eigen/LU>
#include <optional>
#include <string>
#include <vector>

namespace saccade {

/// Intrinsic calibration of one camera.
struct CameraIntrinsics {
  int width = 0;          ///< image width in pixels
  int height = 0;         ///< image height in pixels
  double fx = 0, fy = 0;  ///< focal lengths in pixels
  double cx = 0, cy = 0;  ///< principal point in pixels
  /// OpenCV distortion coefficients: empty, or 4, 5 or 8 values (k1 k2 p1 p2 [k3 [k4 k5 k6]]).
  std::vector<double> distortion;

  /// Empty when the intrinsics are usable; otherwise what is wrong with them.
  std::string Problem() const;
  /// Throws std::invalid_argument with Problem() when the intrinsics are unusable.
  void Check() const;
  bool HasDistortion() const;
  /// Horizontal field of view in radians (of the undistorted pinhole).
  double HorizontalFov() const;
};

/// A calibrated camera: projection of points in its frame and back-projection of pixels.
class PinholeCamera {
 public:
  PinholeCamera() = default;
  explicit PinholeCamera(CameraIntrinsics intrinsics);

  const CameraIntrinsics& intrinsics() const { return k_; }
  int width() const { return k_.width; }
  int height() const { return k_.height; }

  /// Projects a point given in the camera frame to distorted pixel coordinates.
  /// Returns nothing for a point on or behind the camera plane (z <= min_depth).
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_in_cam, double min_depth = 1e-9) const;

  /// Distorted pixel -> normalised undistorted image coordinates (x/z, y/z).
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& pixel) const;
  /// Normalised undistorted coordinates -> distorted pixel.
  Eigen::Vector2d NormalizedToPixel(const Eigen::Vector2d& normalized) const;

  /// Back-projects a pixel to the unit-length ray direction in the camera frame.
  Eigen::Vector3d PixelToRay(const Eigen::Vector2d& pixel) const;
  /// Back-projects a pixel at a known depth (z in the camera frame) to a point in the camera frame.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel, double depth) const;

  /// True when the pixel lies inside the image (with an optional margin in pixels).
  bool InImage(const Eigen::Vector2d& pixel, double margin = 0.0) const;

 private:
  /// Applies the distortion model to normalised coordinates; optionally its 2x2 Jacobian.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* jacobian) const;

  CameraIntrinsics k_;
};

}  // namespace saccade
