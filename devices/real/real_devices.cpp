#include "devices/real/real_devices.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace saccade {

RealDevices::RealDevices(const std::string& device_file, std::unique_ptr<UsbBus> bus)
    : file_(ReadDeviceFile(device_file)), head_(LoadDeviceHead(file_)), bus_(std::move(bus)) {
  if (!bus_) bus_ = MakeLibusbBus();
  actuator_ = std::make_unique<MaestroHead>(*bus_, head_.model, file_.maestro);
  std::vector<CaptureSource> sources;
  for (const DeviceCamera& s : file_.streams) sources.push_back({MakeVideoCaptureStream(s.device), s.cameras});
  MaestroHead* head = actuator_.get();
  cameras_ = std::make_unique<CaptureCameras>(
      std::move(sources), [head] { return head->State(); }, file_.capture);
}

RealDevices::~RealDevices() {
  cameras_.reset();  // its readers ask the head for its state
  actuator_.reset();
}

std::string RealDevices::Describe() const {
  std::string cams;
  for (const DeviceCamera& s : file_.streams) {
    std::string names;
    for (CameraId c : s.cameras) names += (names.empty() ? "" : "+") + CameraName(c);
    cams += (cams.empty() ? "" : ", ") + names + " " + s.device.device;
  }
  return "real head (" + file_.path + "): " + actuator_->Describe() + "; cameras " + cams;
}

DeviceListing ListDevices(UsbBus* bus, const std::string& video_dir) {
  DeviceListing out;
  std::unique_ptr<UsbBus> own;
  try {
    if (!bus) {
      own = MakeLibusbBus();
      bus = own.get();
    }
    for (const UsbDeviceInfo& d : bus->List()) {
      if (d.vendor != maestro::kVendorId) continue;
      const auto model = maestro::ModelFromProduct(d.product);
      if (!model) continue;
      ConnectedController c{d, maestro::ModelName(*model), ""};
      if (d.open_status == UsbStatus::kAccess)
        c.note = "permission denied: " + UdevHint();
      else if (d.open_status != UsbStatus::kOk)
        c.note = UsbStatusName(d.open_status);
      out.controllers.push_back(std::move(c));
    }
  } catch (const std::exception& e) {
    out.usb_error = e.what();
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(video_dir, ec)) {
    for (const auto& entry : fs::directory_iterator(video_dir, ec)) {
      const std::string node = entry.path().filename().string();
      if (node.rfind("video", 0) != 0) continue;
      ConnectedCamera cam{"/dev/" + node, ""};
      std::ifstream name(entry.path() / "name");
      std::getline(name, cam.name);
      out.cameras.push_back(std::move(cam));
    }
  }
  std::sort(out.cameras.begin(), out.cameras.end(),
            [](const ConnectedCamera& a, const ConnectedCamera& b) { return a.device < b.device; });
  return out;
}

}  // namespace saccade
