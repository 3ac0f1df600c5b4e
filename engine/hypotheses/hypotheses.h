#pragma once
// Object hypotheses in a stereo point cloud (the paper's section III).
//
// Peripheral view: smooth surface patches are searched for with RANSAC (planes, spheres, upright
// cylinders; the model with the largest consensus wins each round); the inliers of each fit form
// a hypothesis and leave the cloud, until no fit has enough inliers. The remaining points are
// clustered by X-means; a cluster with enough points and a sufficient point-per-volume ratio is a
// hypothesis too. Every surface hypothesis is split again by X-means where the BIC says it spans
// several clusters (planes through the fronts of objects standing in a row, for instance).
//
// The supporting table is recognised first and never reported as an object: it is the lowest
// horizontal plane (normal along the world's vertical, known from the head's kinematics) with
// enough inliers spread wider than any object; its inliers and every point below it are removed
// before the search. Without such a plane no table is assumed and nothing is removed.
//
// Foveal view: the whole foveal point cloud is one hypothesis (the paper's section III.B).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/hypotheses/ransac.h"
#include "engine/hypotheses/surfaces.h"
#include "engine/hypotheses/xmeans.h"
#include "engine/util/option_fields.h"

namespace saccade {

enum class SurfaceKind { kPlane, kSphere, kCylinder, kCluster, kFoveal };
const char* SurfaceName(SurfaceKind kind);

struct Hypothesis {
  int id = -1;
  SurfaceKind kind = SurfaceKind::kCluster;
  std::vector<int> points;                             ///< indices into the point cloud
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< mean of the points (the paper's eq. 1)
  PlaneModel plane;                                    ///< for kPlane
  SphereModel sphere;                                  ///< for kSphere
  CylinderModel cylinder;                              ///< for kCylinder
};

struct HypothesisOptions {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< the world's vertical
  double surface_threshold = 0.008;               ///< metres: inlier distance to a surface
  int min_surface_points = 12;                    ///< a surface with fewer inliers is no hypothesis
  int ransac_trials = 600;                        ///< per model and round
  /// A surface keeps only its largest group of inliers connected by steps of at most this many
  /// metres, and the models compete by that group's size: a plane that cuts through the fronts of
  /// two objects far apart must not outbid the surface of either.
  double connect_radius = 0.04;
  double table_threshold = 0.012;  ///< metres: inlier distance to the table plane
  int min_table_points = 25;       ///< fewer and no table is assumed
  /// The table's inliers must span at least this much (metres) along both horizontal axes, which
  /// the top of an object does not; the lowest such horizontal plane is the table.
  double min_table_extent = 0.3;
  double below_table_margin = 0.01;  ///< points this far below the table are dropped
  XMeansOptions xmeans;
  int min_cluster_points = 6;         ///< smallest cluster that is a hypothesis
  double min_cluster_density = 3000;  ///< points per cubic metre of the cluster's bounding box
  int min_part_points = 4;            ///< a part of a split surface smaller than this is dropped
  bool split_surfaces = true;
  uint64_t seed = 1;
  void Check() const;
  /// The fields, once (engine/util/option_fields.h).
  template <class Self, class V>
  static void Fields(Self& o, V& v) {
    v.Field("up", o.up, "the world's vertical");
    v.Field("surface_threshold", o.surface_threshold, Range::Above(0), "metres from a surface of its inliers");
    v.Field("min_surface_points", o.min_surface_points, Range::AtLeast(3),
            "a surface with fewer inliers is no hypothesis");
    v.Field("ransac_trials", o.ransac_trials, Range::AtLeast(1), "per model and round");
    v.Field("connect_radius", o.connect_radius, Range::Above(0),
            "a surface keeps its largest group of inliers connected by steps of at most this (metres)");
    v.Field("table_threshold", o.table_threshold, Range::Above(0), "metres above the table of a point on it");
    v.Field("min_table_points", o.min_table_points, Range::AtLeast(1), "fewer and no table is assumed");
    v.Field("min_table_extent", o.min_table_extent, Range::AtLeast(0),
            "metres the table's inliers must span along both horizontal axes");
    v.Field("below_table_margin", o.below_table_margin, "points this far below the table are dropped");
    v.Group("xmeans", o.xmeans);
    v.Field("min_cluster_points", o.min_cluster_points, Range::AtLeast(1), "smallest cluster that is a hypothesis");
    v.Field("min_cluster_density", o.min_cluster_density, Range::AtLeast(0),
            "points per cubic metre of the cluster's bounding box");
    v.Field("min_part_points", o.min_part_points, Range::AtLeast(1),
            "a part of a split surface smaller than this is dropped");
    v.Field("split_surfaces", o.split_surfaces, "split every hypothesis again by X-means where the BIC says so");
    v.Field("seed", o.seed, "the random stream of the fits");
  }
};

struct SupportPlane {
  bool found = false;
  PlaneModel plane;
  std::vector<int> points;  ///< inliers
};

struct HypothesisReport {
  std::vector<Hypothesis> hypotheses;  ///< largest first; ids 0, 1, ...
  SupportPlane table;
  std::vector<int> unassigned;  ///< points in no hypothesis (not the table's)
  int surface_rounds = 0;
  double ms = 0;
};

/// Peripheral hypotheses of a point cloud in the world frame.
HypothesisReport GenerateHypotheses(const std::vector<Eigen::Vector3d>& points, const HypothesisOptions& options);

/// The foveal hypothesis: all points of the foveal cloud.
Hypothesis FovealHypothesis(const std::vector<Eigen::Vector3d>& points);

}  // namespace saccade
