#pragma once
// Surface models for object hypotheses (the paper's section III.A, after Bevec & Ude's earlier
// work): planes, spheres and cylinders, as RANSAC estimators (see ransac.h).
//
// Cylinders: household cylinders (cans, bottles, jars) stand upright on the table, and the world's
// vertical is known from the head's kinematics, so the cylinder estimator fits cylinders whose axis
// is parallel to a given `up` direction: three points fix the circle of their projection on the
// horizontal plane. A sparse stereo point cloud has no reliable normals, which a general 5-DOF
// cylinder fit from few points would need.

#include <Eigen/Core>
#include <array>
#include <vector>

namespace saccade {

struct PlaneModel {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit length
  double offset = 0;                                  ///< normal . x = offset on the plane
};

struct PlaneEstimator {
  using Model = PlaneModel;
  static constexpr int kSampleSize = 3;
  bool Fit(const std::array<Eigen::Vector3d, 3>& s, Model* m) const;
  double Residual(const Model& m, const Eigen::Vector3d& x) const { return std::abs(m.normal.dot(x) - m.offset); }
  bool Refine(const std::vector<Eigen::Vector3d>& inliers, Model* m) const;  ///< total least squares (PCA)
};

/// Horizontal planes z' = h in a frame whose vertical is `up` (for finding the supporting table).
struct HorizontalPlaneEstimator {
  using Model = PlaneModel;
  static constexpr int kSampleSize = 1;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  bool Fit(const std::array<Eigen::Vector3d, 1>& s, Model* m) const;
  double Residual(const Model& m, const Eigen::Vector3d& x) const { return std::abs(m.normal.dot(x) - m.offset); }
  bool Refine(const std::vector<Eigen::Vector3d>& inliers, Model* m) const;
};

struct SphereModel {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;
};

struct SphereEstimator {
  using Model = SphereModel;
  static constexpr int kSampleSize = 4;
  double min_radius = 0.02, max_radius = 0.15;  ///< metres (household objects)
  bool Fit(const std::array<Eigen::Vector3d, 4>& s, Model* m) const;
  double Residual(const Model& m, const Eigen::Vector3d& x) const { return std::abs((x - m.centre).norm() - m.radius); }
  bool Refine(const std::vector<Eigen::Vector3d>& inliers, Model* m) const;  ///< algebraic least squares
};

struct CylinderModel {
  Eigen::Vector3d point_on_axis = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit length
  double radius = 0;
};

struct UprightCylinderEstimator {
  using Model = CylinderModel;
  static constexpr int kSampleSize = 3;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double min_radius = 0.015, max_radius = 0.12;  ///< metres
  bool Fit(const std::array<Eigen::Vector3d, 3>& s, Model* m) const;
  double Residual(const Model& m, const Eigen::Vector3d& x) const;
  bool Refine(const std::vector<Eigen::Vector3d>& inliers, Model* m) const;  ///< least-squares circle
};

}  // namespace saccade
