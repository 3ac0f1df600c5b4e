#pragma once
// Helpers for the simulator tests on random YCB scenes: the YCB meshes of the data directory,
// the head placed as `ycb_five.json` places it, and ground-truth look-ups.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "devices/sim/random_scene.h"
#include "devices/sim/renderer.h"
#include "engine/geometry/head_model.h"
#include "engine/session/learning.h"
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

/// `data:ycb/NAME` for each of `names` (YCB folder names), in their order.
inline std::vector<std::string> YcbReferences(const std::vector<std::string>& names) {
  std::vector<std::string> refs;
  for (const auto& n : names) refs.push_back("data:ycb/" + n);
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

/// The ground-truth id that most of `points` show; `pixel_of(i)` gives point i's image position.
template <typename PixelOf>
uint16_t MajorityId(const cv::Mat& ids, const std::vector<int>& points, PixelOf pixel_of) {
  std::map<uint16_t, int> count;
  for (int i : points) ++count[IdAt(ids, pixel_of(i))];
  if (count.empty()) return 0;
  return std::max_element(count.begin(), count.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
}

/// Whether a feature is on `object` by the simulator's ground truth: its pixel shows the object,
/// or (a feature on the object's outline, whose pixel may show what is behind) a pixel within
/// 2 px does and the feature's 3-D point lies on the object's surface there: its depth within
/// `depth_tolerance` of the rendered depth of that pixel.
inline bool OnObject(const sim::CameraRender& truth, const Isometry3d& camera_from_world, cv::Point2f px,
                     const Eigen::Vector3d& world, uint16_t object, double depth_tolerance) {
  if (IdAt(truth.ids, px) == object) return true;
  const double z = (camera_from_world * world).z();
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const int u = static_cast<int>(std::lround(px.x)) + dx, v = static_cast<int>(std::lround(px.y)) + dy;
      if (u < 0 || v < 0 || u >= truth.ids.cols || v >= truth.ids.rows) continue;
      if (truth.ids.at<uint16_t>(v, u) == object && std::abs(truth.depth.at<float>(v, u) - z) <= depth_tolerance)
        return true;
    }
  }
  return false;
}

/// The first of a session's peripheral hypotheses whose majority ground-truth id (in `ids`, the
/// first view's id map) is an object not in `done`: its id and that object, or (-1, 0).
inline std::pair<int, uint16_t> HypothesisOnNewObject(const cv::Mat& ids, const LearningSnapshot& s,
                                                      const std::set<uint16_t>& done = {}) {
  for (const Hypothesis& h : s.hypotheses) {
    const uint16_t majority =
        MajorityId(ids, h.points, [&](int i) { return s.peripheral.left_px[static_cast<size_t>(i)]; });
    if (majority > sim::kIdBackground && !done.count(majority)) return {h.id, majority};
  }
  return {-1, 0};
}

}  // namespace saccade::test
