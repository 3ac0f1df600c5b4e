#pragma once
// Kinematic model of a Karlsruhe-style foveated stereo head, read from URDF (urdfdom).
//
// Seven revolute joints in a fixed order (docs/architecture.md, "Frames and units"):
//   neck_pitch, neck_roll, neck_yaw, head_tilt, eyes_tilt (common), left_eye_pan, right_eye_pan
// and four camera optical frames (OpenCV convention: x right, y down, z forward) named
//   peripheral_left_optical, peripheral_right_optical, foveal_left_optical, foveal_right_optical.
// Forward kinematics is the product of the URDF joint origins and the joint rotations along each
// chain from the root link to a camera (a serial chain per camera, evaluated with Eigen).

#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/geometry/camera.h"
#include "engine/geometry/rigid.h"

namespace saccade {

inline constexpr int kNumJoints = 7;
enum class JointId : int { kNeckPitch = 0, kNeckRoll, kNeckYaw, kHeadTilt, kEyesTilt, kLeftEyePan, kRightEyePan };
/// Joint angles in radians, in the order of JointId.
using JointState = std::array<double, kNumJoints>;
/// The URDF joint names, in the order of JointId.
const std::array<std::string, kNumJoints>& JointNames();

inline constexpr int kNumCameras = 4;
enum class CameraId : int { kPeripheralLeft = 0, kPeripheralRight, kFovealLeft, kFovealRight };
inline constexpr std::array<CameraId, kNumCameras> kAllCameras = {CameraId::kPeripheralLeft, CameraId::kPeripheralRight,
                                                                  CameraId::kFovealLeft, CameraId::kFovealRight};
/// "peripheral_left", "peripheral_right", "foveal_left", "foveal_right".
const std::string& CameraName(CameraId camera);
/// The URDF link of a camera's optical frame: CameraName(camera) + "_optical".
std::string CameraLinkName(CameraId camera);
inline int Index(CameraId c) { return static_cast<int>(c); }
inline int Index(JointId j) { return static_cast<int>(j); }

/// Thrown for a URDF that cannot serve as a head model.
class HeadModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// Thrown for a joint state that the head cannot take.
class JointLimitError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A revolute joint of a chain, expressed in the root frame at some joint state.
struct JointAxisInBase {
  int joint = -1;                                    ///< index into JointState
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   ///< unit rotation axis
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< a point on the axis
};

struct JointLimit {
  double lower = 0;     ///< radians
  double upper = 0;     ///< radians
  double velocity = 0;  ///< maximum speed, radians per second
};

class HeadModel {
 public:
  /// Reads a URDF file; throws HeadModelError naming the file and the problem.
  static HeadModel FromUrdfFile(const std::string& path);
  /// Parses URDF text; `source` names it in error messages.
  static HeadModel FromUrdfString(const std::string& xml, const std::string& source);

  const std::array<JointLimit, kNumJoints>& limits() const { return limits_; }
  const std::string& root_link() const { return root_; }

  /// Empty when every joint is finite and within its limits; otherwise a message naming the
  /// first joint that is not, its value and its range.
  std::string LimitViolation(const JointState& q) const;
  /// Throws JointLimitError with LimitViolation(q) when q is not admissible.
  void CheckJointState(const JointState& q) const;
  /// The closest admissible joint state.
  JointState Clamp(const JointState& q) const;

  /// Pose of a link (e.g. a camera optical frame) in the root frame for joint state q.
  /// Does not check limits. Throws HeadModelError for an unknown link.
  Isometry3d BaseFromLink(const std::string& link, const JointState& q) const;
  /// The same, and the moving joints of the chain from the root to `link` (root first), for
  /// Jacobians: a joint turning by dq moves a point p of the link by dq * axis x (p - origin).
  /// `axes` may be null.
  Isometry3d BaseFromLink(const std::string& link, const JointState& q, std::vector<JointAxisInBase>* axes) const;
  Isometry3d BaseFromCamera(CameraId camera, const JointState& q) const;
  std::array<Isometry3d, kNumCameras> BaseFromCameras(const JointState& q) const;

 private:
  struct Step {
    Isometry3d origin;     ///< parent link -> joint frame at zero angle
    int joint = -1;        ///< index into JointState, or -1 for a fixed joint
    Eigen::Vector3d axis;  ///< rotation axis in the joint frame (unit length)
  };
  std::array<JointLimit, kNumJoints> limits_{};
  std::map<std::string, std::vector<Step>, std::less<>> chains_;  // link -> steps from the root
  std::string root_;
};

/// A head: its kinematic model, the intrinsics of its four cameras and where its root link
/// stands in the world.
struct Head {
  HeadModel model;
  std::array<CameraIntrinsics, kNumCameras> intrinsics;
  Isometry3d world_from_base = Isometry3d::Identity();

  PinholeCamera Camera(CameraId camera) const { return PinholeCamera(intrinsics[Index(camera)]); }
  Isometry3d WorldFromCamera(CameraId camera, const JointState& q) const {
    return world_from_base * model.BaseFromCamera(camera, q);
  }
  std::array<Isometry3d, kNumCameras> WorldFromCameras(const JointState& q) const;
};

/// Loads a head description directory: `head.urdf` and one OpenCV calibration file per camera
/// (`peripheral_left.yml`, `peripheral_right.yml`, `foveal_left.yml`, `foveal_right.yml`).
Head LoadHead(const std::string& directory);

/// The head description shipped in assets/head (installed or in the source tree).
std::string DefaultHeadDirectory();

}  // namespace saccade
