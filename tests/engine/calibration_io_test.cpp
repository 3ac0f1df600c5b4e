#include "engine/geometry/calibration_io.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/core.hpp>
#include <sstream>

#include "engine/geometry/head_model.h"

namespace saccade {
namespace {
namespace fs = std::filesystem;

fs::path Temp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("saccade_calib_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

void Write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

std::string MessageOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const CalibrationError& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationIo, CameraFileRoundTrips) {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = 530.5;
  k.fy = 529.25;
  k.cx = 318.1;
  k.cy = 241.9;
  k.distortion = {-0.2, 0.05, 0.001, -0.002, 0.01};
  const fs::path path = Temp("cam.yml");
  WriteCameraCalibration(path.string(), k);
  const CameraIntrinsics r = ReadCameraCalibration(path.string());
  EXPECT_EQ(r.width, 640);
  EXPECT_EQ(r.height, 480);
  EXPECT_DOUBLE_EQ(r.fx, k.fx);
  EXPECT_DOUBLE_EQ(r.fy, k.fy);
  EXPECT_DOUBLE_EQ(r.cx, k.cx);
  EXPECT_DOUBLE_EQ(r.cy, k.cy);
  EXPECT_EQ(r.distortion, k.distortion);
}

TEST(CalibrationIo, StereoFileRoundTrips) {
  StereoCalibration c = ReadStereoCalibration(DefaultHeadDirectory() + "/peripheral_stereo.yml");
  c.right_from_left = MakeIsometry({-0.09, 0.001, 0.002}, 0.01, -0.02, 0.03);
  c.rms_reprojection_error = 0.42;
  const fs::path path = Temp("stereo.yml");
  WriteStereoCalibration(path.string(), c);
  const StereoCalibration r = ReadStereoCalibration(path.string());
  EXPECT_LT((r.right_from_left.matrix() - c.right_from_left.matrix()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(r.rms_reprojection_error, 0.42);
  EXPECT_DOUBLE_EQ(r.left.fx, c.left.fx);
}

TEST(CalibrationIo, AcceptsOpenCvs14TermDistortionWhenTheExtraTermsAreZero) {
  // cv::calibrateCamera with CALIB_THIN_PRISM_MODEL / TILTED_MODEL writes 12 or 14 terms.
  const fs::path path = Temp("opencv_written.yml");
  {
    cv::FileStorage fs(path.string(), cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 501, 240, 0, 0, 1);
    fs << "distortion_coefficients" << (cv::Mat_<double>(1, 14) << 0.1, -0.1, 0, 0, 0.02, 0, 0, 0, 0, 0, 0, 0, 0, 0);
  }
  const CameraIntrinsics k = ReadCameraCalibration(path.string());
  EXPECT_EQ(k.distortion.size(), 8u);
  EXPECT_DOUBLE_EQ(k.fy, 501);
}

TEST(CalibrationIo, MissingFieldIsNamedWithTheFile) {
  const fs::path path = Temp("missing.yml");
  Write(path,
        "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0,0,0,0,0]\n");
  const std::string message = MessageOf([&] { ReadCameraCalibration(path.string()); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("camera_matrix"), std::string::npos) << message;
  EXPECT_NE(message.find("missing"), std::string::npos) << message;
}

TEST(CalibrationIo, MalformedFilesAreRefusedWithAMessage) {
  const fs::path garbage = Temp("garbage.yml");
  Write(garbage, "this: is: not: [valid yaml\n\x01\x02");
  EXPECT_NE(MessageOf([&] { ReadCameraCalibration(garbage.string()); }).find(garbage.string()), std::string::npos);
  EXPECT_NE(MessageOf([&] { ReadCameraCalibration("/nonexistent.yml"); }).find("does not exist"), std::string::npos);

  const fs::path bad_k = Temp("bad_k.yml");
  Write(bad_k,
        "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
        "camera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [1,0,0,1]\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0,0,0,0,0]\n");
  EXPECT_NE(MessageOf([&] { ReadCameraCalibration(bad_k.string()); }).find("3x3"), std::string::npos);

  const fs::path bad_size = Temp("bad_size.yml");
  Write(bad_size,
        "%YAML:1.0\n---\nimage_width: -5\nimage_height: 480\n"
        "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [500,0,320,0,500,240,0,0,1]\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0,0,0,0,0]\n");
  EXPECT_NE(MessageOf([&] { ReadCameraCalibration(bad_size.string()); }).find("image size"), std::string::npos);

  const fs::path bad_r = Temp("bad_r.yml");
  StereoCalibration c = ReadStereoCalibration(DefaultHeadDirectory() + "/foveal_stereo.yml");
  WriteStereoCalibration(bad_r.string(), c);
  {
    std::ifstream in(bad_r);
    std::stringstream s;
    s << in.rdbuf();
    std::string text = s.str();
    const size_t r = text.find("R: !!opencv-matrix");
    const size_t data = text.find("data: [", r);
    text.replace(data, text.find("]", data) - data + 1, "data: [ 2., 0., 0., 0., 1., 0., 0., 0., 1. ]");
    Write(bad_r, text);
  }
  const std::string message = MessageOf([&] { ReadStereoCalibration(bad_r.string()); });
  EXPECT_NE(message.find("'R'"), std::string::npos) << message;
  EXPECT_NE(message.find("rotation"), std::string::npos) << message;
}

}  // namespace
}  // namespace saccade
