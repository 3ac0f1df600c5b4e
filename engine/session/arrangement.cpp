#include "engine/session/arrangement.h"

#include <algorithm>
#include <cmath>

namespace saccade {

int TableLayout::Find(const std::string& name) const {
  for (size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == name) return static_cast<int>(i);
  return -1;
}

TableCameraView CameraOnTable(const Isometry3d& world_from_camera, const CameraIntrinsics& k, bool foveal,
                              double reach) {
  TableCameraView view;
  view.foveal = foveal;
  const Eigen::Vector3d o = world_from_camera.translation();
  if (k.fx <= 0 || k.fy <= 0 || k.width <= 0 || k.height <= 0) return view;
  // The image border, clockwise from the top-left corner, 8 samples per side: a border ray that
  // crosses the horizon bends the outline, which the corners alone would miss.
  constexpr int kPerSide = 8;
  const double w = k.width, h = k.height;
  std::vector<Eigen::Vector2d> border;
  for (int i = 0; i < kPerSide; ++i) border.emplace_back(w * i / kPerSide, 0);
  for (int i = 0; i < kPerSide; ++i) border.emplace_back(w, h * i / kPerSide);
  for (int i = 0; i < kPerSide; ++i) border.emplace_back(w - w * i / kPerSide, h);
  for (int i = 0; i < kPerSide; ++i) border.emplace_back(0, h - h * i / kPerSide);
  for (const Eigen::Vector2d& px : border) {
    const Eigen::Vector3d ray =
        world_from_camera.linear() * Eigen::Vector3d((px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy, 1).normalized();
    // Where the ray meets z = 0, or `reach` out along it (in the table plane) when it meets the
    // plane farther or not at all.
    double t = reach;
    if (ray.z() < -1e-9) t = std::min(reach, -o.z() / ray.z());
    const Eigen::Vector3d p = o + t * ray;
    view.outline.emplace_back(p.x(), p.y());
  }
  return view;
}

}  // namespace saccade
