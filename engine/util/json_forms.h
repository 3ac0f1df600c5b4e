#pragma once
// The JSON forms of geometry that Saccade writes (recordings, the subcommands' outputs): a point as
// [x, y, z] and a rigid transform as its 4x4 matrix, row by row (nlohmann-json).

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "engine/geometry/rigid.h"

namespace saccade {

inline nlohmann::json VecJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

inline nlohmann::json MatrixJson(const Isometry3d& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({t(r, 0), t(r, 1), t(r, 2), t(r, 3)});
  return rows;
}

}  // namespace saccade
