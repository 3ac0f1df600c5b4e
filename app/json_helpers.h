#pragma once
// JSON forms of the geometry that the subcommands write (nlohmann-json): a point as [x, y, z], a
// rigid transform as its 4x4 matrix, row by row.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "engine/geometry/rigid.h"

namespace saccade::app {

inline nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

inline nlohmann::json Matrix(const Isometry3d& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({t(r, 0), t(r, 1), t(r, 2), t(r, 3)});
  return rows;
}

}  // namespace saccade::app
