#include "engine/geometry/calibration_io.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <opencv2/core.hpp>
#include <sstream>

#include "engine/geometry/head_model.h"
#include "tests/support/scratch_dir.h"

namespace saccade {
namespace {
namespace fs = std::filesystem;

fs::path Temp(const std::string& name) {
  const fs::path dir = test::ProcessScratchDir("saccade_calib_");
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

// Found by tests/fuzz/fuzz_calibration: a YAML file whose top level is a sequence made OpenCV's
// FileStorage assert inside operator[], and the exception did not name the file.
TEST(CalibrationIo, AFileWhoseTopLevelIsNotAMapIsRefusedWithTheFile) {
  for (const std::string text : {"%YAML:1.0\n---\n- 1\n- 2\n", "%YAML:1.0\n--- 5\n"}) {
    const fs::path path = Temp("not_a_map.yml");
    Write(path, text);
    for (const auto& read : std::vector<std::function<void()>>{[&] { ReadCameraCalibration(path.string()); },
                                                               [&] { ReadStereoCalibration(path.string()); }}) {
      const std::string message = MessageOf(read);
      EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << text << ": " << message;
    }
  }
}

// Found by tests/fuzz/fuzz_calibration: a matrix whose "dt" key is garbled made OpenCV's reader throw
// std::length_error, which escaped without the file's name.
TEST(CalibrationIo, AMatrixWithAGarbledHeaderIsRefusedWithTheFileAndTheField) {
  const fs::path path = Temp("garbled_dt.yml");
  Write(path,
        "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
        "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   :dt d\x1a   data: [ 1600.0, 0., 319.5, 0., 1600.0, "
        "239.5, 0., 0., 1. ]\n"
        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0,0,0,0,0]\n");
  const std::string message = MessageOf([&] { ReadCameraCalibration(path.string()); });
  EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
}

// Found by tests/fuzz/fuzz_calibration: a garbled "cols" made OpenCV ask for a 48 GiB matrix.
TEST(CalibrationIo, AMatrixHeaderOutOfRangeIsRefusedBeforeReadingIt) {
  const std::string head = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  const std::string dist =
      "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0,0,0,0,0]\n";
  for (const std::string k :
       {"   rows: 3\n   cols: 1073741824\n   dt: d\n   data: [ 533.0, 0., 319.5, 0., 533.0, 239.5, 0., 0., 1. ]\n",
        "   rows: 3\n   cols: \xc6\n   dt: d\n   data: [ 533.0, 0., 319.5, 0., 533.0, 239.5, 0., 0., 1. ]\n",
        "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 533.0, 0., 319.5 ]\n"}) {
    const fs::path path = Temp("bad_header.yml");
    Write(path, head + "camera_matrix: !!opencv-matrix\n" + k + dist);
    const std::string message = MessageOf([&] { ReadCameraCalibration(path.string()); });
    EXPECT_EQ(message.rfind(path.string() + ": field 'camera_matrix': not a matrix", 0), 0u) << k << ": " << message;
  }
}

// Found by tests/fuzz/fuzz_calibration: OpenCV 4.6's YAML parser never returns on some malformed files
// (a ']' that closes nothing; an indented first field followed by a line without a colon, or by a
// second document). They, and the other files OpenCV does not write (control characters, lines
// that are neither keys nor items), are refused before the parser sees them. Run on another thread
// so that a hang fails the test instead of stopping the suite.
TEST(CalibrationIo, AFileThatHangsOpenCvsParserIsRefused) {
  struct Case {
    std::string text, message;
  };
  for (const Case& c :
       {Case{"%YAML:1.0\n--- a: x.]\n\n. ]\n-0,]\n", ": line 2: ']' closes nothing"},
        Case{"%YAML:1.0\n---\n# matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: 1600.0, 8., 1. ]\n"
             "D---\n   data: [ -0.093, 0., 0. ]\n",
             ": line 4: the first field is indented"},
        Case{"%YAML:1.0\n---\na: [ 1, 2\n", ": '[' is never closed"},
        Case{std::string("%YAML:1.0\n---\nrows: 3\0\0\n", 24), ": line 3: a control character (byte 0x00)"},
        Case{"%YAML:1.0x\n   ros: ).\nim0\n-- ", ": line 2: the first field is indented"},
        Case{"%YAML:1.0\nros: ).\nim0\n-- ", ": line 3: not a line of YAML as OpenCV writes it"},
        Case{"%YAML:1.0\n  rnws:  c\n\n---\n- x\n-\n", ": line 2: the first field is indented"},
        Case{"%YAML:1.0\nrnws: c\n---\n- x\n", ": line 3: a second document"},
        Case{"%YAML:1.0\n---\n   %YAML: ze0.0\n---\n# f\n", ": line 3: the first field is indented"},
        Case{"%YAML:1.0\n---\n---\na: 1\n", ": line 3: a second document"}}) {
    const fs::path path = Temp("hangs_opencv.yml");
    Write(path, c.text);
    auto message =
        std::async(std::launch::async, [&] { return MessageOf([&] { ReadCameraCalibration(path.string()); }); });
    if (message.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
      ADD_FAILURE() << "reading " << path << " did not return in 20 s";
      std::fflush(nullptr);
      std::_Exit(1);
    }
    const std::string m = message.get();
    EXPECT_EQ(m.rfind(path.string() + c.message, 0), 0u) << c.text << ": " << m;
  }
  // Files as OpenCV writes them still read.
  EXPECT_EQ(ReadCameraCalibration(DefaultHeadDirectory() + "/foveal_left.yml").width, 640);
  EXPECT_GT(ReadStereoCalibration(DefaultHeadDirectory() + "/foveal_stereo.yml").left.fx, 0);
}

// Found by tests/fuzz/fuzz_middlebury: a width of 3e31 was cast to int (undefined behaviour).
TEST(CalibrationIo, MiddleburySizesMustBeWholeNumbersInRange) {
  const std::string cams =
      "cam0=[1733.74 0 792.27; 0 1733.74 541.89; 0 0 1]\ncam1=[1733.74 0 792.27; 0 1733.74 541.89; 0 0 1]\n";
  const std::string rest = "doffs=0\nbaseline=536.62\n";
  struct Case {
    std::string fields, field;
  };
  for (const Case& c : {Case{"width=2.96444e+31\nheight=1000\nndisp=170\n", "'width'"},
                        Case{"width=1500\nheight=-1000\nndisp=170\n", "'height'"},
                        Case{"width=1500\nheight=1000\nndisp=1e300\n", "'ndisp'"},
                        Case{"width=1500.5\nheight=1000\nndisp=170\n", "'width'"}}) {
    const fs::path path = Temp("calib.txt");
    Write(path, cams + rest + c.fields);
    const std::string message = MessageOf([&] { ReadMiddleburyCalibration(path.string()); });
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << c.fields << ": " << message;
    EXPECT_NE(message.find(c.field), std::string::npos) << c.fields << ": " << message;
    EXPECT_NE(message.find("whole number"), std::string::npos) << message;
  }
  const fs::path good = Temp("calib.txt");
  Write(good, cams + rest + "width=1500\nheight=1000\nndisp=170\n");
  const MiddleburyCalibration m = ReadMiddleburyCalibration(good.string());
  EXPECT_EQ(m.stereo.left.width, 1500);
  EXPECT_EQ(m.ndisp, 170);
}

}  // namespace
}  // namespace saccade
