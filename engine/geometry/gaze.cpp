#include "engine/geometry/gaze.h"
#include "engine/util/timing.h"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace saccade {
namespace {

constexpr int kUnknowns = kNumJoints + 2;  // seven joints, two virtual prismatic joints
using Vector9d = Eigen::Matrix<double, kUnknowns, 1>;
using Matrix69d = Eigen::Matrix<double, 6, kUnknowns>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

const std::array<CameraId, 2> kFoveal = {CameraId::kFovealLeft, CameraId::kFovealRight};

/// Distance (pixels) of a point's image to the principal point, the camera's pose given in the
/// frame of the point; infinity when the point is not in front of the camera.
double ResidualPx(const Head& head, CameraId camera, const Isometry3d& frame_from_camera,
                  const Eigen::Vector3d& point) {
  const CameraIntrinsics& k = head.intrinsics[static_cast<size_t>(Index(camera))];
  const auto px = head.Camera(camera).Project(frame_from_camera.inverse() * point, 1e-6);
  if (!px) return std::numeric_limits<double>::infinity();
  return (*px - Eigen::Vector2d(k.cx, k.cy)).norm();
}

}  // namespace

void GazeOptions::Check() const {
  CheckRanges(*this, "gaze: ");
  if (!(reachable_px >= tolerance_px)) throw std::invalid_argument("gaze: reachable_px must be >= tolerance_px");
}

double FovealResidualPx(const Head& head, CameraId camera, const JointState& q, const Eigen::Vector3d& point_in_world) {
  return ResidualPx(head, camera, head.WorldFromCamera(camera, q), point_in_world);
}

GazeSolution SolveGaze(const Head& head, const JointState& start, const Eigen::Vector3d& target_in_world,
                       const GazeOptions& options) {
  options.Check();
  head.model.CheckJointState(start);
  if (!target_in_world.allFinite()) throw std::invalid_argument("gaze: the target is not a finite point");
  const auto t0 = SteadyClock::now();
  const auto& limits = head.model.limits();
  const Eigen::Vector3d target = head.world_from_base.inverse() * target_in_world;  // base frame

  JointState preferred = start;
  for (int j = Index(JointId::kEyesTilt); j < kNumJoints; ++j) {
    preferred[static_cast<size_t>(j)] =
        std::clamp(0.0, limits[static_cast<size_t>(j)].lower, limits[static_cast<size_t>(j)].upper);
  }

  Vector9d x;
  for (int j = 0; j < kNumJoints; ++j) x[j] = start[static_cast<size_t>(j)];
  std::array<std::vector<JointAxisInBase>, 2> axes;
  std::array<Isometry3d, 2> base_from_cam;
  auto state = [&](const Vector9d& v) {
    JointState q;
    for (int j = 0; j < kNumJoints; ++j) q[static_cast<size_t>(j)] = v[j];
    return q;
  };
  auto kinematics = [&](const Vector9d& v) {
    const JointState q = state(v);
    for (int e = 0; e < 2; ++e)
      base_from_cam[static_cast<size_t>(e)] =
          head.model.BaseFromLink(CameraLinkName(kFoveal[static_cast<size_t>(e)]), q, &axes[static_cast<size_t>(e)]);
  };
  kinematics(x);
  for (int e = 0; e < 2; ++e) {
    const Isometry3d& c = base_from_cam[static_cast<size_t>(e)];
    const Eigen::Vector3d to_target = target - c.translation();
    const double along = to_target.dot(c.linear().col(2));
    x[kNumJoints + e] = along > options.min_distance ? along : to_target.norm();
  }

  GazeSolution out;
  Vector9d best_x = x;
  double best_residual = std::numeric_limits<double>::infinity();
  // The residual at the posture of the last kinematics() call (its camera poses are at hand).
  auto residual_px = [&]() {
    return std::max(ResidualPx(head, kFoveal[0], base_from_cam[0], target),
                    ResidualPx(head, kFoveal[1], base_from_cam[1], target));
  };

  int iteration = 0;
  for (; iteration < options.max_iterations; ++iteration) {
    // Task: both virtual end points (camera centre + length * optical axis) at the target.
    Vector6d r;
    Matrix69d J = Matrix69d::Zero();
    for (int e = 0; e < 2; ++e) {
      const Isometry3d& c = base_from_cam[static_cast<size_t>(e)];
      const Eigen::Vector3d axis = c.linear().col(2);
      const Eigen::Vector3d end = c.translation() + x[kNumJoints + e] * axis;
      r.segment<3>(3 * e) = target - end;
      for (const JointAxisInBase& a : axes[static_cast<size_t>(e)]) {
        J.block<3, 1>(3 * e, a.joint) = a.axis.cross(end - a.origin);
      }
      J.block<3, 1>(3 * e, kNumJoints + e) = axis;
    }
    const double res = residual_px();
    const bool in_front = x[kNumJoints] > options.min_distance && x[kNumJoints + 1] > options.min_distance;
    if (in_front && res < best_residual) {
      best_residual = res;
      best_x = x;
    }
    // The step: the smallest change of posture, in the metric P of the posture weights, that
    // solves the linearised task, i.e. minimise (x + dx - preferred)' P (x + dx - preferred)
    // subject to J dx = r (damped):
    //   dx = -d + P^-1 J' (J P^-1 J' + lambda^2 I)^-1 (r + J d),   d = x - preferred.
    // The virtual joints have no preferred length (d = 0) and a small weight: they are free.
    // Joints that sit at a limit and would be pushed beyond it are frozen (P^-1 = 0, d = 0) and
    // the step is solved again without them.
    Vector9d p_inv, d = Vector9d::Zero();
    for (int j = 0; j < kNumJoints; ++j) {
      p_inv[j] = 1.0 / options.posture_weight[static_cast<size_t>(j)];
      d[j] = x[j] - preferred[static_cast<size_t>(j)];
    }
    p_inv[kNumJoints] = p_inv[kNumJoints + 1] = 1.0 / options.virtual_weight;
    Vector9d dx = Vector9d::Zero();
    for (int pass = 0; pass <= kNumJoints; ++pass) {
      const Matrix6d A =
          J * p_inv.asDiagonal() * J.transpose() + options.damping * options.damping * Matrix6d::Identity();
      dx = -d + p_inv.asDiagonal() * J.transpose() * A.ldlt().solve(r + J * d);
      bool changed = false;
      for (int j = 0; j < kNumJoints; ++j) {
        if (p_inv[j] == 0) continue;
        const auto& l = limits[static_cast<size_t>(j)];
        if ((x[j] + dx[j] > l.upper && x[j] >= l.upper - 1e-9) || (x[j] + dx[j] < l.lower && x[j] <= l.lower + 1e-9)) {
          p_inv[j] = 0;
          d[j] = 0;
          changed = true;
        }
      }
      if (!changed) break;
    }
    const double largest = dx.head<kNumJoints>().cwiseAbs().maxCoeff();
    if (largest > options.max_step) dx *= options.max_step / largest;
    x += dx;
    for (int j = 0; j < kNumJoints; ++j) {
      x[j] = std::clamp(x[j], limits[static_cast<size_t>(j)].lower, limits[static_cast<size_t>(j)].upper);
    }
    kinematics(x);
    if (res < options.tolerance_px && in_front && dx.head<kNumJoints>().cwiseAbs().maxCoeff() < options.tolerance_rad) {
      ++iteration;
      break;
    }
  }
  {
    const double res = residual_px();
    const bool in_front = x[kNumJoints] > options.min_distance && x[kNumJoints + 1] > options.min_distance;
    // Where the search ended is the answer when it fixates the target (it is also the most
    // natural posture); otherwise the posture that came nearest.
    if (in_front && (res <= best_residual || res < options.tolerance_px)) {
      best_residual = res;
      best_x = x;
    }
  }
  if (!std::isfinite(best_residual)) best_x = x;  // never in front: report where the search ended
  out.joints = head.model.Clamp(state(best_x));
  out.iterations = iteration;
  for (int e = 0; e < 2; ++e) {
    out.residual_px[static_cast<size_t>(e)] =
        FovealResidualPx(head, kFoveal[static_cast<size_t>(e)], out.joints, target_in_world);
    out.distance[static_cast<size_t>(e)] = best_x[kNumJoints + e];
  }
  out.max_residual_px = std::max(out.residual_px[0], out.residual_px[1]);
  const bool in_front = out.distance[0] > options.min_distance && out.distance[1] > options.min_distance &&
                        std::isfinite(out.max_residual_px);
  out.reachable = in_front && out.max_residual_px <= options.reachable_px;
  if (!out.reachable) {
    std::ostringstream why;
    if (!in_front) {
      why << "the target is not in front of both foveal cameras in any posture found";
    } else {
      why << "the target stays " << out.max_residual_px << " px from the foveal image centre (more than "
          << options.reachable_px << " px) at the best posture within the joint limits";
    }
    out.message = why.str();
  }
  out.ms = MsSince(t0);
  return out;
}

}  // namespace saccade
