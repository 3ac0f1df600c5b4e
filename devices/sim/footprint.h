#pragma once
// Footprints of objects on the table: convex polygons in the table plane (world x, y).

#include <Eigen/Core>
#include <vector>

namespace saccade::sim {

using Polygon = std::vector<Eigen::Vector2d>;

/// Convex hull (counter-clockwise) of points in the plane.
Polygon ConvexHull(const std::vector<Eigen::Vector2d>& points);
/// The polygon rotated by `yaw` about the origin, then moved by (x, y).
Polygon Place(const Polygon& polygon, double x, double y, double yaw);
/// Smallest distance between two convex polygons; 0 when they touch or overlap.
double ConvexDistance(const Polygon& a, const Polygon& b);
/// True when the convex polygons share interior area (separating axis test).
bool ConvexOverlap(const Polygon& a, const Polygon& b);
/// True when every vertex lies inside the axis-aligned rectangle [lo, hi] shrunk by `margin`.
bool InsideRect(const Polygon& polygon, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double margin = 0);

}  // namespace saccade::sim
