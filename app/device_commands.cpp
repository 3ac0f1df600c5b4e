// `saccade devices list` and `saccade devices check FILE`: what is connected, and whether a device
// file's head and cameras open, answer and give frames.
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/commands.h"
#include "app/output.h"
#include "devices/real/real_devices.h"
#include "engine/util/timing.h"

namespace saccade::app {
namespace {
using nlohmann::json;

void RunList(bool as_json) {
  const DeviceListing l = ListDevices();
  if (as_json) {
    json controllers = json::array(), cameras = json::array();
    for (const auto& c : l.controllers)
      controllers.push_back({{"model", c.model},
                             {"serial", c.usb.serial},
                             {"bus", c.usb.bus},
                             {"address", c.usb.address},
                             {"product_id", c.usb.product},
                             {"note", c.note}});
    for (const auto& c : l.cameras) cameras.push_back({{"device", c.device}, {"name", c.name}});
    std::printf("%s\n",
                json{{"controllers", controllers}, {"cameras", cameras}, {"usb_error", l.usb_error}}.dump(1).c_str());
    return;
  }
  std::printf("head controllers (Pololu Maestro, USB vendor 1ffb):\n");
  if (!l.usb_error.empty()) std::printf("  the USB bus could not be listed: %s\n", l.usb_error.c_str());
  if (l.controllers.empty()) std::printf("  none found\n");
  for (const auto& c : l.controllers)
    std::printf("  %s, serial %s, %s%s%s\n", c.model.c_str(), c.usb.serial.empty() ? "?" : c.usb.serial.c_str(),
                c.usb.Where().c_str(), c.note.empty() ? "" : ": ", c.note.c_str());
  std::printf("cameras (V4L2):\n");
  if (l.cameras.empty()) std::printf("  none found\n");
  for (const auto& c : l.cameras) std::printf("  %s  %s\n", c.device.c_str(), c.name.c_str());
}

void RunCheck(const std::string& file, const std::string& out) {
  RealDevices devices(file);
  std::printf("%s\n", devices.Describe().c_str());
  const JointState q = devices.actuator().State();
  std::printf("joints now:");
  for (double v : q) std::printf(" %.3f", v);
  std::printf(" rad\n");
  const auto t0 = SteadyClock::now();
  const FrameResult r = devices.cameras().Grab();
  const double ms = MsSince(t0);
  if (!r.ok) throw std::runtime_error(r.error);
  std::printf("one synchronised grab in %.0f ms:", ms);
  for (CameraId c : kAllCameras) {
    const cv::Mat& image = r.frames.images[static_cast<size_t>(Index(c))];
    std::printf(" %s %dx%d", CameraName(c).c_str(), image.cols, image.rows);
    if (!out.empty()) {
      std::filesystem::create_directories(out);
      WritePng(std::filesystem::path(out) / (CameraName(c) + ".png"), image);
    }
  }
  std::printf("\n");
}

}  // namespace

void RegisterDeviceCommands(CLI::App& app, std::vector<Command>& commands) {
  auto* devices = app.add_subcommand("devices", "Real head controllers and cameras");
  devices->require_subcommand(1);
  auto* list = devices->add_subcommand("list", "The head controllers (Pololu Maestro over USB) and cameras connected");
  list->footer(
      "\nController: model, serial, bus and device; \"permission denied\", with how to install the udev\n"
      "rule, for one the user may not open. Cameras: /dev/video* with the driver's name. \"none found\" for\n"
      "each when there are none. The device file: docs/devices.md.");
  auto as_json = std::make_shared<bool>(false);
  list->add_flag("--json", *as_json, "print JSON");
  commands.push_back({list, [as_json] { RunList(*as_json); }});
  auto* check = devices->add_subcommand(
      "check", "Open a device file's head controller and cameras, read the joints and grab one set of frames");
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  check->add_option("FILE", *file, "device file (JSON)")->required();
  check->add_option("--out", *out, "write the four frames there as PNG");
  commands.push_back({check, [file, out] { RunCheck(*file, *out); }});
}

}  // namespace saccade::app
