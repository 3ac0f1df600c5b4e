#pragma once
// Helpers for the simulator tests on random YCB scenes: the YCB meshes of the data directory,
// the head placed as `ycb_five.json` places it, and ground-truth look-ups.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "devices/sim/random_scene.h"
#include "engine/geometry/head_model.h"
#include "engine/util/data_dir.h"

namespace saccade::test {

/// `data:ycb/NAME` for every folder of `ycb_dir` with a textured.obj, sorted.
inline std::vector<std::string> YcbMeshReferences(const std::string& ycb_dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> refs;
  for (const auto& e : fs::directory_iterator(ycb_dir)) {
    if (fs::exists(e.path() / "textured.obj")) refs.push_back("data:ycb/" + e.path().filename().string());
  }
  std::sort(refs.begin(), refs.end());
  return refs;
}

/// What random YCB scenes are made of: the meshes of the data directory's `ycb` folder, the
/// shipped head and the scene `ycb_five.json` (table, lights, head pose and posture), the head
/// placed where that scene puts it.
struct YcbScenes {
  sim::MeshLibrary library;
  Head head = LoadHead(DefaultHeadDirectory());
  sim::Scene base;
  explicit YcbScenes(const std::string& ycb_dir)
      : library(YcbMeshReferences(ycb_dir)),
        base(sim::ReadSceneFile(AssetsDir() + "/scenes/ycb_five.json", head.model)) {
    head.world_from_base = base.WorldFromHeadBase();
  }
};

/// The ground-truth id at an image position (nearest pixel, clamped to the image).
inline uint16_t IdAt(const cv::Mat& ids, double x, double y) {
  const int u = std::clamp(static_cast<int>(std::lround(x)), 0, ids.cols - 1);
  const int v = std::clamp(static_cast<int>(std::lround(y)), 0, ids.rows - 1);
  return ids.at<uint16_t>(v, u);
}
inline uint16_t IdAt(const cv::Mat& ids, cv::Point2f p) { return IdAt(ids, p.x, p.y); }

}  // namespace saccade::test
