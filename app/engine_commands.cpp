// Subcommands that need only the engine: calibrate, stereo.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/commands.h"
#include "engine/features/stereo_matcher.h"
#include "engine/geometry/calibration_io.h"
#include "engine/geometry/stereo_calibrator.h"

namespace saccade::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

cv::Size ParseBoard(const std::string& text) {
  const size_t x = text.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument(text);
    size_t a = 0, b = 0;
    const int w = std::stoi(text.substr(0, x), &a), h = std::stoi(text.substr(x + 1), &b);
    if (a != x || b != text.size() - x - 1 || w < 2 || h < 2) throw std::invalid_argument(text);
    return {w, h};
  } catch (const std::exception&) {
    throw std::invalid_argument("--board: '" + text + "' is not COLSxROWS of inner corners, e.g. 9x6");
  }
}

void RunCalibrate(const std::string& list, const std::string& board, double square, const std::string& out) {
  ChessboardOptions options;
  options.board = ParseBoard(board);
  options.square_size = square;
  const StereoCalibrationResult r = CalibrateStereo(ReadStereoImageList(list), options);
  for (const auto& s : r.skipped) std::printf("skipped %s\n", s.c_str());
  WriteStereoCalibration(out, r.calibration);
  std::printf(
      "calibrated from %d pairs: RMS reprojection error %.3f px (left alone %.3f, right alone %.3f); "
      "baseline %.4f (units of --square); written to %s\n",
      r.pairs_used, r.rms, r.left_rms, r.right_rms, r.calibration.right_from_left.translation().norm(), out.c_str());
}

cv::Mat ReadImage(const std::string& path) {
  if (!fs::exists(path)) throw std::runtime_error(path + ": image does not exist");
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) throw std::runtime_error(path + ": image is empty or cannot be decoded");
  return image;
}

json Points(const FeatureSet& f) {
  json out = json::array();
  for (const auto& k : f.keypoints) {
    out.push_back({{"x", k.pt.x},
                   {"y", k.pt.y},
                   {"size", k.size},
                   {"source", k.class_id == static_cast<int>(PointSource::kHarris) ? "harris" : "mser"}});
  }
  return out;
}

void RunStereo(const std::string& left_path, const std::string& right_path, const std::string& calib_path,
               double min_depth, double max_depth, const std::string& out) {
  StereoMatchOptions options;
  StereoCalibration calibration;
  if (IsMiddleburyCalibration(calib_path)) {
    const MiddleburyCalibration mb = ReadMiddleburyCalibration(calib_path);
    calibration = mb.stereo;
    options.min_depth = 0.95 * mb.Depth(mb.ndisp);
    options.max_depth = 1.05 * mb.Depth(0);
  } else {
    calibration = ReadStereoCalibration(calib_path);
  }
  const cv::Mat left = ReadImage(left_path), right = ReadImage(right_path);
  if (min_depth > 0) options.min_depth = min_depth;
  if (max_depth > 0) options.max_depth = max_depth;
  for (const auto& [path, image, k] :
       {std::tuple{left_path, left, calibration.left}, std::tuple{right_path, right, calibration.right}}) {
    if (image.cols != k.width || image.rows != k.height) {
      throw std::runtime_error(path + ": image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                               " but the calibration " + calib_path + " is for " + std::to_string(k.width) + "x" +
                               std::to_string(k.height));
    }
  }
  const StereoGeometry geometry = StereoGeometry::FromCalibration(calibration);
  const FeatureSet fl = ExtractFeatures(left, {}), fr = ExtractFeatures(right, {});
  const StereoMatchReport report = MatchStereo(fl, fr, geometry, options);
  json matches = json::array();
  for (const auto& m : report.matches) {
    matches.push_back({{"left", m.left},
                       {"right", m.right},
                       {"left_px", {m.left_px.x, m.left_px.y}},
                       {"right_px", {m.right_px.x, m.right_px.y}},
                       {"point", {m.point_in_left.x(), m.point_in_left.y(), m.point_in_left.z()}},
                       {"descriptor_distance", m.descriptor_distance},
                       {"zncc", m.zncc},
                       {"color_bgr", {m.color[0], m.color[1], m.color[2]}}});
  }
  const json doc = {{"left_image", left_path},
                    {"right_image", right_path},
                    {"calibration", calib_path},
                    {"frame", "3-D points in the left camera's frame (OpenCV optical frame), metres"},
                    {"left_points", Points(fl)},
                    {"right_points", Points(fr)},
                    {"matches", matches},
                    {"report",
                     {{"left_points", report.left_points},
                      {"right_points", report.right_points},
                      {"with_candidates", report.with_candidates},
                      {"after_ratio", report.after_ratio},
                      {"after_mutual", report.after_mutual},
                      {"after_zncc", report.after_zncc},
                      {"triangulated", report.triangulated},
                      {"supported", report.supported},
                      {"along_line", report.along_line},
                      {"features_ms", fl.detect_ms + fl.describe_ms + fr.detect_ms + fr.describe_ms},
                      {"matching_ms", report.ms}}}};
  if (fs::path(out).has_parent_path()) fs::create_directories(fs::path(out).parent_path());
  std::ofstream file(out);
  if (!file) throw std::runtime_error(out + ": cannot write");
  file << doc.dump(1) << "\n";
  std::printf("%zu + %zu interest points, %zu matches (%.0f ms); written to %s\n", fl.keypoints.size(),
              fr.keypoints.size(), report.matches.size(),
              fl.detect_ms + fl.describe_ms + fr.detect_ms + fr.describe_ms + report.ms, out.c_str());
}

}  // namespace

void RegisterEngineCommands(CLI::App& app, std::vector<Command>& commands) {
  {
    auto* sub = app.add_subcommand("calibrate", "Stereo calibration from chessboard image pairs");
    sub->footer(
        "\nWrites the OpenCV YAML stereo calibration the rest of the program reads (M1 D1 M2 D2 R T) and\n"
        "prints the RMS reprojection error.");
    auto list = std::make_shared<std::string>();
    auto board = std::make_shared<std::string>("9x6");
    auto square = std::make_shared<double>(1.0);
    auto out = std::make_shared<std::string>();
    sub->add_option("--pairs", *list, "image list (OpenCV stereo_calib format: left/right names alternating)")
        ->required();
    sub->add_option("--board", *board, "inner corners, COLSxROWS")->capture_default_str();
    sub->add_option("--square", *square, "edge of a square in the unit wanted for T (metres for a real board)")
        ->capture_default_str();
    sub->add_option("--out", *out, "calibration file to write (OpenCV YAML)")->required();
    commands.push_back({sub, [=] { RunCalibrate(*list, *board, *square, *out); }});
  }
  {
    auto* sub = app.add_subcommand("stereo", "Interest points, stereo matches and 3-D points of one stereo pair");
    sub->footer(
        "\nThe calibration is an OpenCV YAML stereo calibration (M1 D1 M2 D2 R T) or a Middlebury calib.txt,\n"
        "whose disparity range then sets the depth range. Writes the interest points of both images, the\n"
        "matches (each with its left and right image positions) and their 3-D points in the left camera's\n"
        "frame.");
    auto left = std::make_shared<std::string>();
    auto right = std::make_shared<std::string>();
    auto calib = std::make_shared<std::string>();
    auto min_depth = std::make_shared<double>(0);
    auto max_depth = std::make_shared<double>(0);
    auto out = std::make_shared<std::string>();
    sub->add_option("--left", *left, "left image")->required();
    sub->add_option("--right", *right, "right image")->required();
    sub->add_option("--calib", *calib, "OpenCV YAML stereo calibration or Middlebury calib.txt")->required();
    sub->add_option("--min-depth", *min_depth, "metres (default: 0.2, or from a Middlebury ndisp)");
    sub->add_option("--max-depth", *max_depth, "metres (default: 6, or from a Middlebury doffs)");
    sub->add_option("--out", *out, "JSON file to write")->required();
    commands.push_back({sub, [=] { RunStereo(*left, *right, *calib, *min_depth, *max_depth, *out); }});
  }
}

}  // namespace saccade::app
