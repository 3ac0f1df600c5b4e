#pragma once
// What the subcommands write: images (a failure names the file) and the project's JSON forms.

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

#include "engine/util/json_forms.h"

namespace saccade::app {

inline nlohmann::json Vec(const Eigen::Vector3d& v) { return VecJson(v); }
inline nlohmann::json Matrix(const Isometry3d& t) { return MatrixJson(t); }

inline void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image)) throw std::runtime_error(path.string() + ": cannot write image");
}

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out.flush()) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace saccade::app
