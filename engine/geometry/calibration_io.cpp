#include "engine/geometry/calibration_io.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <sstream>
#include <string_view>

namespace saccade {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& field, const std::string& what) {
  std::ostringstream out;
  out << path << ": ";
  if (!field.empty()) out << "field '" << field << "': ";
  out << what;
  throw CalibrationError(out.str());
}

/// A line of YAML as OpenCV writes it, outside flow brackets: "%YAML:1.0", "---", "key: value",
/// "key:", or sequence items "- value".
bool IsOpenCvYamlLine(std::string_view line) {
  auto trim = [](std::string_view v) {
    const size_t a = v.find_first_not_of(" \t\r");
    if (a == std::string_view::npos) return std::string_view();
    return v.substr(a, v.find_last_not_of(" \t\r") - a + 1);
  };
  std::string_view rest = trim(line);
  if (rest.empty() || rest.front() == '#' || rest == "---" || rest.rfind("%YAML", 0) == 0) return true;
  bool item = false;
  while (!rest.empty() && rest.front() == '-' && (rest.size() == 1 || rest[1] == ' ' || rest[1] == '\t')) {
    rest = trim(rest.substr(1));
    item = true;
  }
  if (item) return true;  // a sequence item holds any value
  size_t key = 0;
  if (!rest.empty() && (std::isalpha(static_cast<unsigned char>(rest[0])) || rest[0] == '_')) {
    while (key < rest.size() && (std::isalnum(static_cast<unsigned char>(rest[key])) || rest[key] == '_' ||
                                 rest[key] == '-' || rest[key] == '.'))
      ++key;
  } else if (!rest.empty() && rest[0] == '"') {
    key = rest.find('"', 1);
    if (key == std::string_view::npos) return false;
    ++key;
  }
  return key > 0 && key < rest.size() && rest[key] == ':' && (key + 1 == rest.size() || rest[key + 1] == ' ');
}

/// OpenCV 4.6's YAML parser loops forever on some malformed files (found by
/// tests/fuzz/fuzz_calibration: a ']' that closes nothing, an indented first field followed by a
/// line without a colon or by a second document). Files are refused before the parser sees them
/// unless they look as OpenCV writes them: text without control characters but tabs, brackets
/// outside comments and quotes in pairs, and (YAML) every line outside brackets a directive, a
/// document start, a "key:" or a "- item"; one document, whose first field is not indented.
void RefuseWhatHangsTheParser(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::string open;      // the brackets still open, innermost last
  bool yaml = true;      // false for XML or JSON, which OpenCV's FileStorage also reads
  bool content = false;  // a field or item seen
  bool started = false;  // "---" seen
  for (int number = 1; std::getline(in, line); ++number) {
    if (number == 1) {
      const size_t a = line.find_first_not_of(" \t\r");
      yaml = a == std::string::npos || (line[a] != '<' && line[a] != '{');
    }
    const bool in_brackets = !open.empty();
    char quote = 0;
    for (const char c : line) {
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r') {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
        Fail(path, "", "line " + std::to_string(number) + ": a control character (byte " + hex + "): not a text file");
      }
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#') {
        break;
      } else if (c == '[' || c == '{') {
        open.push_back(c);
      } else if (c == ']' || c == '}') {
        if (open.empty() || open.back() != (c == ']' ? '[' : '{'))
          Fail(path, "", "line " + std::to_string(number) + ": '" + std::string(1, c) + "' closes nothing");
        open.pop_back();
      }
    }
    if (yaml && !in_brackets) {
      // One document, whose first field starts the line (OpenCV writes no other kind).
      const size_t a = line.find_first_not_of(" \t\r");
      if (a != std::string::npos && line[a] != '#' && !(a == 0 && line[0] == '%' && !content && !started)) {
        if (line.compare(a, 3, "---") == 0 && line.find_first_not_of(" \t\r", a + 3) == std::string::npos) {
          if (content || started) Fail(path, "", "line " + std::to_string(number) + ": a second document (\"---\")");
          started = true;
        } else {
          if (!content && a != 0) Fail(path, "", "line " + std::to_string(number) + ": the first field is indented");
          content = true;
        }
      }
    }
    if (yaml && !in_brackets && !IsOpenCvYamlLine(line))
      Fail(
          path, "",
          "line " + std::to_string(number) + ": not a line of YAML as OpenCV writes it (\"key: value\" or \"- item\")");
  }
  if (!open.empty()) Fail(path, "", "'" + std::string(1, open.back()) + "' is never closed");
}

cv::FileStorage Open(const std::string& path) {
  if (!std::filesystem::exists(path)) Fail(path, "", "file does not exist");
  RefuseWhatHangsTheParser(path);
  cv::FileStorage fs;
  bool opened = false;
  try {
    opened = fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    Fail(path, "", std::string("not a valid OpenCV YAML/XML file (") + e.err + ")");
  } catch (const std::exception& e) {
    Fail(path, "", std::string("not a valid OpenCV YAML/XML file (") + e.what() + ")");
  }
  if (!opened) Fail(path, "", "cannot be opened as OpenCV YAML/XML");
  // Fields are looked up by name: the top level must be a map (OpenCV asserts it otherwise).
  if (!fs.root().isMap()) Fail(path, "", "not a calibration: its top level is not a map of named fields");
  return fs;
}

cv::FileNode Require(const cv::FileStorage& fs, const std::string& path, const std::string& field) {
  cv::FileNode node;
  try {
    node = fs[field];  // looks in every document: each must be a map
  } catch (const cv::Exception& e) {
    Fail(path, field, std::string("cannot be looked up (") + e.err + ")");
  }
  if (node.empty() || node.isNone()) Fail(path, field, "missing");
  return node;
}

int ReadInt(const cv::FileStorage& fs, const std::string& path, const std::string& field) {
  cv::FileNode node = Require(fs, path, field);
  if (!node.isInt()) Fail(path, field, "must be an integer");
  return static_cast<int>(node);
}

cv::Mat ReadMat(const cv::FileStorage& fs, const std::string& path, const std::string& field) {
  cv::FileNode node = Require(fs, path, field);
  // Check the header before OpenCV reads the matrix: a garbled "cols" can ask it for gigabytes.
  if (!node.isMap()) Fail(path, field, "not a matrix (expected !!opencv-matrix with rows, cols, dt and data)");
  for (const char* dim : {"rows", "cols"}) {
    const cv::FileNode n = node[dim];
    if (!n.isInt() || static_cast<int>(n) < 1 || static_cast<int>(n) > 64)
      Fail(path, field, std::string("not a matrix (\"") + dim + "\" must be a whole number from 1 to 64)");
  }
  const cv::FileNode data = node["data"];
  if (!data.isSeq() ||
      data.size() != static_cast<size_t>(static_cast<int>(node["rows"]) * static_cast<int>(node["cols"])))
    Fail(path, field, "not a matrix (\"data\" must hold rows x cols numbers)");
  cv::Mat mat;
  try {
    node >> mat;
  } catch (const cv::Exception& e) {
    Fail(path, field, std::string("not a matrix (") + e.err + ")");
  } catch (const std::exception& e) {  // a malformed header can make OpenCV's reader ask for absurd sizes
    Fail(path, field, std::string("not a matrix (") + e.what() + ")");
  }
  if (mat.empty()) Fail(path, field, "not a matrix (expected !!opencv-matrix)");
  mat.convertTo(mat, CV_64F);
  if (!cv::checkRange(mat)) Fail(path, field, "has non-finite entries");
  return mat;
}

CameraIntrinsics IntrinsicsFrom(const std::string& path, const std::string& k_field, const cv::Mat& k,
                                const std::string& d_field, const cv::Mat& d, int width, int height) {
  if (k.rows != 3 || k.cols != 3) Fail(path, k_field, "must be a 3x3 matrix");
  if (k.at<double>(0, 1) != 0.0 || k.at<double>(1, 0) != 0.0 || k.at<double>(2, 0) != 0.0 ||
      k.at<double>(2, 1) != 0.0 || k.at<double>(2, 2) != 1.0) {
    Fail(path, k_field, "must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  CameraIntrinsics out;
  out.width = width;
  out.height = height;
  out.fx = k.at<double>(0, 0);
  out.fy = k.at<double>(1, 1);
  out.cx = k.at<double>(0, 2);
  out.cy = k.at<double>(1, 2);
  if (!d.empty()) {
    if (d.rows != 1 && d.cols != 1) Fail(path, d_field, "must be a row or column vector");
    out.distortion.assign(d.begin<double>(), d.end<double>());
    // OpenCV may write 5, 8, 12 or 14 coefficients; we model up to 8 and require the rest zero.
    if (out.distortion.size() > 8) {
      for (size_t i = 8; i < out.distortion.size(); ++i) {
        if (out.distortion[i] != 0.0) Fail(path, d_field, "thin-prism / tilt terms are not supported");
      }
      out.distortion.resize(8);
    }
  }
  if (const std::string problem = out.Problem(); !problem.empty()) Fail(path, k_field, problem);
  return out;
}

cv::Mat KMat(const CameraIntrinsics& k) { return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1); }

cv::Mat DMat(const CameraIntrinsics& k) {
  std::vector<double> d = k.distortion;
  if (d.empty()) d.assign(5, 0.0);
  return cv::Mat(d, true).reshape(1, 1);
}

}  // namespace

CameraIntrinsics ReadCameraCalibration(const std::string& path) {
  cv::FileStorage fs = Open(path);
  const int width = ReadInt(fs, path, "image_width");
  const int height = ReadInt(fs, path, "image_height");
  const cv::Mat k = ReadMat(fs, path, "camera_matrix");
  const cv::Mat d = ReadMat(fs, path, "distortion_coefficients");
  return IntrinsicsFrom(path, "camera_matrix", k, "distortion_coefficients", d, width, height);
}

void WriteCameraCalibration(const std::string& path, const CameraIntrinsics& intrinsics) {
  intrinsics.Check();
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) Fail(path, "", "cannot be opened for writing");
  fs << "image_width" << intrinsics.width << "image_height" << intrinsics.height;
  fs << "camera_matrix" << KMat(intrinsics) << "distortion_coefficients" << DMat(intrinsics);
}

StereoCalibration ReadStereoCalibration(const std::string& path) {
  cv::FileStorage fs = Open(path);
  const int width = ReadInt(fs, path, "image_width");
  const int height = ReadInt(fs, path, "image_height");
  StereoCalibration out;
  out.left = IntrinsicsFrom(path, "M1", ReadMat(fs, path, "M1"), "D1", ReadMat(fs, path, "D1"), width, height);
  out.right = IntrinsicsFrom(path, "M2", ReadMat(fs, path, "M2"), "D2", ReadMat(fs, path, "D2"), width, height);
  const cv::Mat r = ReadMat(fs, path, "R");
  const cv::Mat t = ReadMat(fs, path, "T");
  if (r.rows != 3 || r.cols != 3) Fail(path, "R", "must be a 3x3 rotation matrix");
  if (t.total() != 3) Fail(path, "T", "must have 3 entries");
  Eigen::Matrix3d rot;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot(i, j) = r.at<double>(i, j);
  if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-5 || std::abs(rot.determinant() - 1.0) > 1e-5) {
    Fail(path, "R", "is not a rotation (not orthonormal with determinant +1)");
  }
  const double* tp = t.ptr<double>();
  out.right_from_left.linear() = rot;
  out.right_from_left.translation() = Eigen::Vector3d(tp[0], tp[1], tp[2]);
  if (out.right_from_left.translation().norm() <= 0.0) Fail(path, "T", "baseline is zero");
  cv::FileNode rms = fs["rms"];
  if (!rms.empty() && rms.isReal()) out.rms_reprojection_error = static_cast<double>(rms);
  return out;
}

void WriteStereoCalibration(const std::string& path, const StereoCalibration& c) {
  c.left.Check();
  c.right.Check();
  if (c.left.width != c.right.width || c.left.height != c.right.height) {
    Fail(path, "image_width", "left and right image sizes differ");
  }
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) Fail(path, "", "cannot be opened for writing");
  fs << "image_width" << c.left.width << "image_height" << c.left.height;
  fs << "M1" << KMat(c.left) << "D1" << DMat(c.left) << "M2" << KMat(c.right) << "D2" << DMat(c.right);
  cv::Mat r(3, 3, CV_64F), t(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = c.right_from_left.linear()(i, j);
    t.at<double>(i) = c.right_from_left.translation()(i);
  }
  fs << "R" << r << "T" << t;
  if (c.rms_reprojection_error >= 0) fs << "rms" << c.rms_reprojection_error;
}

double MiddleburyCalibration::Depth(double disparity) const {
  return baseline_m * stereo.left.fx / (disparity + doffs);
}

MiddleburyCalibration ReadMiddleburyCalibration(const std::string& path) {
  std::ifstream in(path);
  if (!in) Fail(path, "", "cannot open the Middlebury calibration");
  std::map<std::string, std::string> fields;
  std::string line;
  while (std::getline(in, line)) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    auto trim = [](std::string s) {
      const size_t a = s.find_first_not_of(" \t\r\n");
      const size_t b = s.find_last_not_of(" \t\r\n");
      return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
    };
    fields[trim(line.substr(0, eq))] = trim(line.substr(eq + 1));
  }
  auto field = [&](const std::string& key) -> const std::string& {
    auto it = fields.find(key);
    if (it == fields.end() || it->second.empty()) Fail(path, key, "missing");
    return it->second;
  };
  auto number = [&](const std::string& key) {
    const std::string& text = field(key);
    try {
      size_t used = 0;
      const double v = std::stod(text, &used);
      if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
      return v;
    } catch (const std::exception&) {
      Fail(path, key, "'" + text + "' is not a number");
    }
  };
  auto matrix = [&](const std::string& key) {
    std::string text = field(key);
    if (text.front() != '[' || text.back() != ']') Fail(path, key, "expected [f 0 cx; 0 f cy; 0 0 1]");
    text = text.substr(1, text.size() - 2);
    for (char& c : text) {
      if (c == ';') c = ' ';
    }
    std::stringstream ss(text);
    std::vector<double> v;
    double x;
    while (ss >> x) v.push_back(x);
    if (v.size() != 9 || !ss.eof()) Fail(path, key, "expected 9 numbers [f 0 cx; 0 f cy; 0 0 1]");
    return cv::Mat(v, true).reshape(1, 3);
  };
  auto integer = [&](const std::string& key, double lo, double hi) {
    const double v = number(key);
    if (v != std::floor(v) || v < lo || v > hi)
      Fail(path, key,
           "'" + field(key) + "' is not a whole number from " + std::to_string(static_cast<long>(lo)) + " to " +
               std::to_string(static_cast<long>(hi)));
    return static_cast<int>(v);
  };
  MiddleburyCalibration out;
  const int width = integer("width", 1, 100000), height = integer("height", 1, 100000);
  out.stereo.left = IntrinsicsFrom(path, "cam0", matrix("cam0"), "", cv::Mat(), width, height);
  out.stereo.right = IntrinsicsFrom(path, "cam1", matrix("cam1"), "", cv::Mat(), width, height);
  out.doffs = number("doffs");
  out.baseline_m = number("baseline") / 1000.0;
  if (!(out.baseline_m > 0)) Fail(path, "baseline", "must be positive (millimetres)");
  out.ndisp = integer("ndisp", 1, 100000);
  out.stereo.right_from_left.translation() = Eigen::Vector3d(-out.baseline_m, 0, 0);
  return out;
}

bool IsMiddleburyCalibration(const std::string& path) {
  std::ifstream in(path);
  std::string first;
  while (std::getline(in, first)) {
    if (first.find_first_not_of(" \t\r") != std::string::npos) break;
  }
  return first.find("cam0") != std::string::npos && first.find('=') != std::string::npos;
}

StereoCalibration ReadAnyStereoCalibration(const std::string& path) {
  if (!std::filesystem::exists(path)) Fail(path, "", "file does not exist or cannot be read");
  return IsMiddleburyCalibration(path) ? ReadMiddleburyCalibration(path).stereo : ReadStereoCalibration(path);
}

}  // namespace saccade
