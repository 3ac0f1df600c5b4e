#include "engine/geometry/stereo_calibrator.h"

#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace saccade {
namespace fs = std::filesystem;

void ChessboardOptions::Check() const {
  if (board.width < 2 || board.height < 2) throw std::invalid_argument("chessboard: need at least 2x2 inner corners");
  if (!(square_size > 0)) throw std::invalid_argument("chessboard: square_size must be > 0");
  if (min_pairs < 1) throw std::invalid_argument("chessboard: min_pairs must be >= 1");
}

std::vector<std::pair<std::string, std::string>> ReadStereoImageList(const std::string& path) {
  if (!fs::exists(path)) throw CalibrationError(path + ": image list does not exist");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw CalibrationError(path + ": cannot be opened as OpenCV XML/YAML");
  } catch (const cv::Exception& e) {
    throw CalibrationError(path + ": not a valid OpenCV XML/YAML file (" + e.err + ")");
  }
  const cv::FileNode list = fs.getFirstTopLevelNode();
  if (list.empty() || !list.isSeq()) throw CalibrationError(path + ": expected a sequence of image names (imagelist)");
  std::vector<std::string> names;
  for (const auto& node : list) {
    if (!node.isString()) throw CalibrationError(path + ": every entry of the image list must be a file name");
    names.push_back((fs::path(path).parent_path() / static_cast<std::string>(node)).string());
  }
  if (names.empty() || names.size() % 2 != 0) {
    throw CalibrationError(path + ": the image list must hold left/right pairs (" + std::to_string(names.size()) +
                           " names)");
  }
  std::vector<std::pair<std::string, std::string>> pairs;
  for (size_t i = 0; i < names.size(); i += 2) pairs.emplace_back(names[i], names[i + 1]);
  return pairs;
}

StereoCalibrationResult CalibrateStereo(const std::vector<std::pair<std::string, std::string>>& pairs,
                                        const ChessboardOptions& options) {
  options.Check();
  StereoCalibrationResult out;
  std::vector<cv::Point3f> board;
  for (int y = 0; y < options.board.height; ++y)
    for (int x = 0; x < options.board.width; ++x)
      board.emplace_back(static_cast<float>(x * options.square_size), static_cast<float>(y * options.square_size), 0.f);
  cv::Size size;
  auto find = [&](const std::string& file, std::vector<cv::Point2f>& corners) {
    const cv::Mat img = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (img.empty()) throw CalibrationError(file + ": image is empty or cannot be read");
    if (size.area() == 0) size = img.size();
    if (img.size() != size) {
      throw CalibrationError(file + ": image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                             ", the others are " + std::to_string(size.width) + "x" + std::to_string(size.height));
    }
    if (!cv::findChessboardCorners(img, options.board, corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      return false;
    }
    cv::cornerSubPix(img, corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
    return true;
  };
  for (const auto& [left, right] : pairs) {
    std::vector<cv::Point2f> l, r;
    const bool found_left = find(left, l);
    const bool found_right = find(right, r);
    if (!found_left || !found_right) {
      out.skipped.push_back(left + " / " + right + ": chessboard not found in " +
                            (!found_left && !found_right ? "either image"
                             : !found_left               ? "the left image"
                                                         : "the right image"));
      continue;
    }
    out.left_corners.push_back(l);
    out.right_corners.push_back(r);
  }
  out.pairs_used = static_cast<int>(out.left_corners.size());
  if (out.pairs_used < options.min_pairs) {
    throw CalibrationError("stereo calibration: the chessboard was found in both images of only " +
                           std::to_string(out.pairs_used) + " pairs; at least " + std::to_string(options.min_pairs) +
                           " are needed");
  }
  const std::vector<std::vector<cv::Point3f>> objects(static_cast<size_t>(out.pairs_used), board);
  cv::Mat k1, d1, k2, d2, rvecs, tvecs;
  out.left_rms = cv::calibrateCamera(objects, out.left_corners, size, k1, d1, rvecs, tvecs);
  out.right_rms = cv::calibrateCamera(objects, out.right_corners, size, k2, d2, rvecs, tvecs);
  cv::Mat r, t, e, f;
  out.rms = cv::stereoCalibrate(objects, out.left_corners, out.right_corners, k1, d1, k2, d2, size, r, t, e, f,
                                cv::CALIB_USE_INTRINSIC_GUESS,
                                cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-6));
  auto intrinsics = [&](const cv::Mat& k, const cv::Mat& d) {
    CameraIntrinsics c;
    c.width = size.width;
    c.height = size.height;
    c.fx = k.at<double>(0, 0);
    c.fy = k.at<double>(1, 1);
    c.cx = k.at<double>(0, 2);
    c.cy = k.at<double>(1, 2);
    c.distortion.assign(d.begin<double>(), d.end<double>());
    return c;
  };
  out.calibration.left = intrinsics(k1, d1);
  out.calibration.right = intrinsics(k2, d2);
  Eigen::Matrix3d rot;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot(i, j) = r.at<double>(i, j);
  out.calibration.right_from_left.linear() = rot;
  out.calibration.right_from_left.translation() = Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
  out.calibration.rms_reprojection_error = out.rms;
  return out;
}

}  // namespace saccade
