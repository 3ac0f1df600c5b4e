#pragma once
// Stereo calibration from chessboard image pairs (Zhang 2000; Bouguet's stereo extension), with
// OpenCV: corners found in every pair (cv::findChessboardCorners, refined by cv::cornerSubPix),
// each camera calibrated alone for a first estimate, then both jointly with their relative pose
// (cv::stereoCalibrate). The result is what `saccade calibrate` writes and the rest reads.

#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "engine/geometry/calibration_io.h"

namespace saccade {

struct ChessboardOptions {
  cv::Size board{9, 6};      ///< inner corners per row and column
  double square_size = 1.0;  ///< edge of a square, in the unit T is wanted in (metres for a real board)
  int min_pairs = 3;         ///< pairs with the board found in both images, at least
  void Check() const;
};

struct StereoCalibrationResult {
  StereoCalibration calibration;
  int pairs_used = 0;
  std::vector<std::string> skipped;    ///< "left / right: reason" for pairs without a usable board
  double rms = 0;                      ///< joint RMS reprojection error, pixels
  double left_rms = 0, right_rms = 0;  ///< single-camera RMS errors, pixels
  /// Corners of each used pair (left, right), for checks and plots.
  std::vector<std::vector<cv::Point2f>> left_corners, right_corners;
};

/// The image list of OpenCV's stereo_calib sample: an XML/YAML file with a sequence "imagelist"
/// of file names, left and right alternating, relative to the list's folder. Throws
/// CalibrationError naming the file and the problem.
std::vector<std::pair<std::string, std::string>> ReadStereoImageList(const std::string& path);

/// Calibrates a stereo pair. Throws CalibrationError for an unreadable image, images of
/// different sizes, or fewer than min_pairs usable pairs.
StereoCalibrationResult CalibrateStereo(const std::vector<std::pair<std::string, std::string>>& pairs,
                                        const ChessboardOptions& options);

}  // namespace saccade
