#include "engine/geometry/head_model.h"

#include <urdf_parser/urdf_parser.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/geometry/calibration_io.h"
#include "engine/util/data_dir.h"

namespace saccade {

const std::array<std::string, kNumJoints>& JointNames() {
  static const std::array<std::string, kNumJoints> names = {"neck_pitch", "neck_roll",    "neck_yaw",     "head_tilt",
                                                            "eyes_tilt",  "left_eye_pan", "right_eye_pan"};
  return names;
}

const std::string& CameraName(CameraId camera) {
  static const std::array<std::string, kNumCameras> names = {"peripheral_left", "peripheral_right", "foveal_left",
                                                             "foveal_right"};
  return names[static_cast<size_t>(Index(camera))];
}

std::string CameraLinkName(CameraId camera) { return CameraName(camera) + "_optical"; }

namespace {

Isometry3d ToIsometry(const urdf::Pose& pose) {
  Isometry3d t = Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

}  // namespace

HeadModel HeadModel::FromUrdfFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw HeadModelError(path + ": cannot open the head model (URDF)");
  std::stringstream text;
  text << in.rdbuf();
  return FromUrdfString(text.str(), path);
}

HeadModel HeadModel::FromUrdfString(const std::string& xml, const std::string& source) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) throw HeadModelError(source + ": not a valid URDF robot description");
  if (!model->getRoot()) throw HeadModelError(source + ": URDF has no root link");

  HeadModel head;
  head.root_ = model->getRoot()->name;
  const auto& names = JointNames();
  for (int i = 0; i < kNumJoints; ++i) {
    urdf::JointConstSharedPtr joint = model->getJoint(names[static_cast<size_t>(i)]);
    if (!joint) throw HeadModelError(source + ": joint '" + names[static_cast<size_t>(i)] + "' is missing");
    if (joint->type != urdf::Joint::REVOLUTE) {
      throw HeadModelError(source + ": joint '" + joint->name + "' must be revolute");
    }
    if (!joint->limits) throw HeadModelError(source + ": joint '" + joint->name + "' has no <limit>");
    JointLimit& limit = head.limits_[static_cast<size_t>(i)];
    limit.lower = joint->limits->lower;
    limit.upper = joint->limits->upper;
    limit.velocity = joint->limits->velocity;
    if (!(limit.lower < limit.upper)) {
      throw HeadModelError(source + ": joint '" + joint->name + "' has lower limit >= upper limit");
    }
    if (!(limit.velocity > 0)) {
      throw HeadModelError(source + ": joint '" + joint->name + "' needs a positive velocity limit");
    }
  }

  // One serial chain per link, from the root down.
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  for (const urdf::LinkSharedPtr& link : links) {
    std::vector<Step> steps;
    for (urdf::LinkConstSharedPtr l = link; l && l->parent_joint; l = l->getParent()) {
      const urdf::JointSharedPtr& j = l->parent_joint;
      Step step;
      step.origin = ToIsometry(j->parent_to_joint_origin_transform);
      step.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
      if (j->type == urdf::Joint::FIXED) {
        step.joint = -1;
      } else {
        auto it = std::find(names.begin(), names.end(), j->name);
        if (it == names.end() || j->type != urdf::Joint::REVOLUTE) {
          throw HeadModelError(source + ": joint '" + j->name +
                               "' is not one of the seven head joints and is not fixed");
        }
        step.joint = static_cast<int>(it - names.begin());
        if (step.axis.norm() < 1e-9) throw HeadModelError(source + ": joint '" + j->name + "' has a zero axis");
        step.axis.normalize();
      }
      steps.push_back(step);
    }
    std::reverse(steps.begin(), steps.end());
    head.chains_[link->name] = std::move(steps);
  }
  for (CameraId camera : kAllCameras) {
    if (!head.chains_.count(CameraLinkName(camera))) {
      throw HeadModelError(source + ": camera link '" + CameraLinkName(camera) + "' is missing");
    }
  }
  return head;
}

std::string HeadModel::LimitViolation(const JointState& q) const {
  for (int i = 0; i < kNumJoints; ++i) {
    const JointLimit& limit = limits_[static_cast<size_t>(i)];
    const double v = q[static_cast<size_t>(i)];
    if (!std::isfinite(v) || v < limit.lower - 1e-12 || v > limit.upper + 1e-12) {
      std::ostringstream out;
      out << "joint " << JointNames()[static_cast<size_t>(i)] << " = " << v << " rad (" << v * 180.0 / M_PI
          << " deg) is outside its limits [" << limit.lower << ", " << limit.upper << "] rad";
      return out.str();
    }
  }
  return {};
}

void HeadModel::CheckJointState(const JointState& q) const {
  if (std::string problem = LimitViolation(q); !problem.empty()) throw JointLimitError(problem);
}

JointState HeadModel::Clamp(const JointState& q) const {
  JointState out = q;
  for (size_t i = 0; i < out.size(); ++i) {
    if (!std::isfinite(out[i])) out[i] = 0.0;
    out[i] = std::clamp(out[i], limits_[i].lower, limits_[i].upper);
  }
  return out;
}

Isometry3d HeadModel::BaseFromLink(const std::string& link, const JointState& q) const {
  return BaseFromLink(link, q, nullptr);
}

Isometry3d HeadModel::BaseFromLink(const std::string& link, const JointState& q,
                                   std::vector<JointAxisInBase>* axes) const {
  auto it = chains_.find(link);
  if (it == chains_.end()) throw HeadModelError("head model has no link '" + link + "'");
  if (axes) axes->clear();
  Isometry3d t = Isometry3d::Identity();
  for (const Step& step : it->second) {
    t = t * step.origin;
    if (step.joint >= 0) {
      if (axes) axes->push_back({step.joint, t.linear() * step.axis, t.translation()});
      t = t * Eigen::AngleAxisd(q[static_cast<size_t>(step.joint)], step.axis);
    }
  }
  return t;
}

Isometry3d HeadModel::BaseFromCamera(CameraId camera, const JointState& q) const {
  return BaseFromLink(CameraLinkName(camera), q);
}

std::array<Isometry3d, kNumCameras> HeadModel::BaseFromCameras(const JointState& q) const {
  std::array<Isometry3d, kNumCameras> out;
  for (CameraId c : kAllCameras) out[static_cast<size_t>(Index(c))] = BaseFromCamera(c, q);
  return out;
}

std::array<Isometry3d, kNumCameras> Head::WorldFromCameras(const JointState& q) const {
  std::array<Isometry3d, kNumCameras> out = model.BaseFromCameras(q);
  for (auto& t : out) t = world_from_base * t;
  return out;
}

Head LoadHead(const std::string& directory) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(directory)) {
    throw HeadModelError(directory + ": head description directory does not exist");
  }
  Head head{HeadModel::FromUrdfFile((fs::path(directory) / "head.urdf").string()), {}, Isometry3d::Identity()};
  for (CameraId c : kAllCameras) {
    head.intrinsics[static_cast<size_t>(Index(c))] =
        ReadCameraCalibration((fs::path(directory) / (CameraName(c) + ".yml")).string());
  }
  return head;
}

std::string DefaultHeadDirectory() { return (std::filesystem::path(AssetsDir()) / "head").string(); }

}  // namespace saccade
