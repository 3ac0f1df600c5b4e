#include "devices/real/device_file.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "engine/geometry/calibration_io.h"

namespace saccade {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

struct Reader {
  std::string file;
  [[noreturn]] void Fail(const std::string& what) const { throw std::runtime_error(file + ": " + what); }
  const json& Object(const json& j, const std::string& key, const std::string& where) const {
    if (!j.contains(key)) Fail(where + ": \"" + key + "\" is missing");
    if (!j[key].is_object()) Fail(where + ": \"" + key + "\" must be an object");
    return j[key];
  }
  double Number(const json& j, const std::string& key, double fallback, const std::string& where, double lo,
                double hi) const {
    if (!j.contains(key)) return fallback;
    if (!j[key].is_number()) Fail(where + ": \"" + key + "\" must be a number");
    const double v = j[key].get<double>();
    if (!(v >= lo && v <= hi)) {
      std::ostringstream s;
      s << where << ": \"" << key << "\" is " << v << ", must be in [" << lo << ", " << hi << "]";
      Fail(s.str());
    }
    return v;
  }
  std::string String(const json& j, const std::string& key, const std::string& where) const {
    if (!j.contains(key)) return "";
    if (!j[key].is_string()) Fail(where + ": \"" + key + "\" must be a string");
    return j[key].get<std::string>();
  }
  void OnlyKeys(const json& j, std::initializer_list<const char*> keys, const std::string& where) const {
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool known = false;
      for (const char* k : keys) known = known || it.key() == k;
      if (!known) {
        std::string list;
        for (const char* k : keys) list += std::string(list.empty() ? "" : ", ") + k;
        Fail(where + ": unknown key \"" + it.key() + "\" (known: " + list + ")");
      }
    }
  }
};

}  // namespace

DeviceFile ReadDeviceFile(const std::string& path) {
  DeviceFile out;
  out.path = path;
  Reader r{path};
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the device file (does it exist?)");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number too large
    r.Fail(std::string("invalid JSON: ") + e.what());
  }
  if (!root.is_object()) r.Fail("the device file must be a JSON object");
  r.OnlyKeys(root, {"format", "version", "head_description", "base_pose", "cameras", "sync", "head"}, "device file");
  if (r.String(root, "format", "device file") != "saccade-devices")
    r.Fail("\"format\" must be \"saccade-devices\" (is this a device file?)");
  if (!root.contains("version") || root["version"] != 1) r.Fail("\"version\" must be 1");
  const fs::path dir = fs::absolute(fs::path(path)).parent_path();
  auto resolve = [&](const std::string& p) { return p.empty() ? p : (dir / p).lexically_normal().string(); };
  out.head_description = resolve(r.String(root, "head_description", "device file"));

  if (root.contains("base_pose")) {
    const json& pose = r.Object(root, "base_pose", "device file");
    r.OnlyKeys(pose, {"position", "yaw"}, "base_pose");
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    if (pose.contains("position")) {
      if (!pose["position"].is_array() || pose["position"].size() != 3)
        r.Fail("base_pose: \"position\" must be [x, y, z]");
      for (int i = 0; i < 3; ++i) {
        if (!pose["position"][static_cast<size_t>(i)].is_number()) r.Fail("base_pose: \"position\" must be numbers");
        p[i] = pose["position"][static_cast<size_t>(i)].get<double>();
      }
    }
    out.world_from_base = MakeIsometry(p, 0, 0, r.Number(pose, "yaw", 0, "base_pose", -7, 7));
  }

  const json& cameras = r.Object(root, "cameras", "device file");
  std::array<int, kNumCameras> given{};
  auto read_device = [&](const json& cam, const std::string& where, CaptureDevice* d) {
    if (!cam.contains("device")) r.Fail(where + ": \"device\" is missing (a path such as /dev/video0, or an index)");
    if (cam["device"].is_number_integer()) {
      const int index = cam["device"].get<int>();
      if (index < 0 || index > 255) r.Fail(where + ": \"device\" index must be 0-255");
      d->device = std::to_string(index);
    } else if (cam["device"].is_string()) {
      d->device = cam["device"].get<std::string>();
      if (d->device.empty()) r.Fail(where + ": \"device\" is empty");
      // A file or an image sequence is relative to the device file; a /dev path is not.
      if (d->device.rfind("/dev/", 0) != 0) d->device = resolve(d->device);
    } else {
      r.Fail(where + ": \"device\" must be a path or an index");
    }
    d->width = static_cast<int>(r.Number(cam, "width", 0, where, 0, 16384));
    d->height = static_cast<int>(r.Number(cam, "height", 0, where, 0, 16384));
    d->fps = r.Number(cam, "fps", 0, where, 0, 1000);
  };
  for (auto it = cameras.begin(); it != cameras.end(); ++it) {
    const std::string& key = it.key();
    const std::string where = "cameras." + key;
    if (!it.value().is_object()) r.Fail(where + " must be an object");
    const json& cam = it.value();
    DeviceCamera stream;
    if (key == "peripheral" || key == "foveal") {
      r.OnlyKeys(cam, {"device", "layout", "width", "height", "fps", "calibration_left", "calibration_right"}, where);
      if (r.String(cam, "layout", where) != "side_by_side")
        r.Fail(where + ": a stereo camera needs \"layout\": \"side_by_side\" (the left image in the left half)");
      read_device(cam, where, &stream.device);
      if (stream.device.width % 2) r.Fail(where + ": the width of a side-by-side frame must be even");
      const bool peripheral = key == "peripheral";
      stream.cameras = {peripheral ? CameraId::kPeripheralLeft : CameraId::kFovealLeft,
                        peripheral ? CameraId::kPeripheralRight : CameraId::kFovealRight};
      out.calibration[static_cast<size_t>(Index(stream.cameras[0]))] =
          resolve(r.String(cam, "calibration_left", where));
      out.calibration[static_cast<size_t>(Index(stream.cameras[1]))] =
          resolve(r.String(cam, "calibration_right", where));
    } else {
      int c = -1;
      for (CameraId id : kAllCameras) c = CameraName(id) == key ? Index(id) : c;
      if (c < 0)
        r.Fail("cameras: unknown camera \"" + key +
               "\" (the four are peripheral_left, peripheral_right, foveal_left, foveal_right; or the pairs "
               "peripheral and foveal)");
      r.OnlyKeys(cam, {"device", "width", "height", "fps", "calibration"}, where);
      read_device(cam, where, &stream.device);
      stream.cameras = {static_cast<CameraId>(c)};
      out.calibration[static_cast<size_t>(c)] = resolve(r.String(cam, "calibration", where));
    }
    for (CameraId id : stream.cameras)
      if (given[static_cast<size_t>(Index(id))]++)
        r.Fail("cameras: " + CameraName(id) + " is given twice (alone and in its pair)");
    out.streams.push_back(std::move(stream));
  }
  for (CameraId c : kAllCameras)
    if (!given[static_cast<size_t>(Index(c))])
      r.Fail("cameras: \"" + CameraName(c) + "\" is missing (give it, or its pair \"" +
             (c == CameraId::kPeripheralLeft || c == CameraId::kPeripheralRight ? "peripheral" : "foveal") + "\")");
  std::sort(out.streams.begin(), out.streams.end(),
            [](const DeviceCamera& a, const DeviceCamera& b) { return Index(a.cameras[0]) < Index(b.cameras[0]); });
  for (size_t a = 0; a < out.streams.size(); ++a)
    for (size_t b = 0; b < a; ++b)
      if (out.streams[a].device.device == out.streams[b].device.device &&
          out.streams[a].device.device.rfind("/dev/", 0) == 0)
        r.Fail("cameras: " + CameraName(out.streams[a].cameras[0]) + " and " + CameraName(out.streams[b].cameras[0]) +
               " are the same device " + out.streams[a].device.device);

  if (root.contains("sync")) {
    const json& sync = r.Object(root, "sync", "device file");
    r.OnlyKeys(sync, {"tolerance_ms", "timeout_ms", "settle_ms"}, "sync");
    out.capture.sync_tolerance_s = r.Number(sync, "tolerance_ms", 20, "sync", 0.1, 10000) / 1000;
    out.capture.frame_timeout_s = r.Number(sync, "timeout_ms", 1000, "sync", 1, 600000) / 1000;
    out.capture.settle_s = r.Number(sync, "settle_ms", 0, "sync", 0, 10000) / 1000;
  }

  const json& head = r.Object(root, "head", "device file");
  r.OnlyKeys(head, {"controller", "serial", "move_timeout_ms", "poll_ms", "joints"}, "head");
  out.controller = r.String(head, "controller", "head");
  if (out.controller != "pololu-maestro")
    r.Fail("head: \"controller\" is \"" + out.controller + "\"; the one supported is \"pololu-maestro\"");
  out.maestro.serial = r.String(head, "serial", "head");
  out.maestro.move_timeout =
      std::chrono::milliseconds(static_cast<long>(r.Number(head, "move_timeout_ms", 3000, "head", 1, 600000)));
  out.maestro.poll = std::chrono::milliseconds(static_cast<long>(r.Number(head, "poll_ms", 10, "head", 0, 1000)));
  const json& joints = r.Object(head, "joints", "head");
  for (auto it = joints.begin(); it != joints.end(); ++it) {
    int j = -1;
    for (int k = 0; k < kNumJoints; ++k) j = JointNames()[static_cast<size_t>(k)] == it.key() ? k : j;
    if (j < 0) {
      std::string list;
      for (const auto& n : JointNames()) list += (list.empty() ? "" : ", ") + n;
      r.Fail("head.joints: unknown joint \"" + it.key() + "\" (the joints are " + list + ")");
    }
    const std::string where = "head.joints." + it.key();
    if (!it.value().is_object()) r.Fail(where + " must be an object");
    const json& jj = it.value();
    r.OnlyKeys(jj, {"channel", "neutral_us", "us_per_radian", "min_us", "max_us", "acceleration", "fixed"}, where);
    ServoJoint& s = out.maestro.joints[static_cast<size_t>(j)];
    s.channel = static_cast<int>(r.Number(jj, "channel", -1, where, -1, 23));
    s.neutral_us = r.Number(jj, "neutral_us", s.neutral_us, where, 1, 16000);
    s.us_per_radian = r.Number(jj, "us_per_radian", s.us_per_radian, where, -100000, 100000);
    s.min_us = r.Number(jj, "min_us", s.min_us, where, 1, 16000);
    s.max_us = r.Number(jj, "max_us", s.max_us, where, 1, 16000);
    s.acceleration = static_cast<uint8_t>(r.Number(jj, "acceleration", 0, where, 0, 255));
    s.fixed = r.Number(jj, "fixed", 0, where, -7, 7);
  }
  try {
    out.maestro.Check();
  } catch (const std::exception& e) {
    r.Fail(e.what());
  }
  return out;
}

Head LoadDeviceHead(const DeviceFile& file) {
  // The head description and calibrations name their own files; the device file that named them
  // comes first, so the user knows which file to mend.
  Head head;
  try {
    head = LoadHead(file.head_description.empty() ? DefaultHeadDirectory() : file.head_description);
  } catch (const std::exception& e) {
    throw std::runtime_error(file.path + ": head_description: " + e.what());
  }
  for (CameraId c : kAllCameras) {
    const size_t i = static_cast<size_t>(Index(c));
    if (file.calibration[i].empty()) continue;
    try {
      head.intrinsics[i] = ReadCameraCalibration(file.calibration[i]);
    } catch (const std::exception& e) {
      throw std::runtime_error(file.path + ": cameras." + CameraName(c) + " calibration: " + e.what());
    }
  }
  for (const DeviceCamera& s : file.streams) {
    const int split = static_cast<int>(s.cameras.size());  // a pair: each image is half the frame's width
    for (CameraId c : s.cameras) {
      const CameraIntrinsics& k = head.intrinsics[static_cast<size_t>(Index(c))];
      const int w = s.device.width / split, h = s.device.height;
      if ((w > 0 && w != k.width) || (h > 0 && h != k.height))
        throw std::runtime_error(file.path + ": cameras." + CameraName(c) + " asks for " + std::to_string(w) + "x" +
                                 std::to_string(h) + (split > 1 ? " (half of its pair's frame)" : "") +
                                 " but its calibration is for " + std::to_string(k.width) + "x" +
                                 std::to_string(k.height));
    }
  }
  head.world_from_base = file.world_from_base;
  return head;
}

}  // namespace saccade
