#pragma once
// A Pololu Maestro on a fake USB bus, for the head controller's tests: it answers the protocol's
// control transfers as the device does (targets, speeds, positions that move towards the
// targets at the set speed, one step per read of the status), and fails on purpose: absent,
// permission denied, unplugged after a number of transfers, servos that never arrive.

#include <algorithm>
#include <map>
#include <memory>
#include <vector>

#include "devices/head/usb.h"

namespace saccade::fake {

struct MaestroState {
  maestro::Model model = maestro::Model::kMini12;
  std::string serial = "00012345";
  bool present = true;
  bool access_denied = false;
  int unplug_after = -1;  ///< transfers until it is unplugged (-1: never)
  bool stuck = false;     ///< positions never move
  std::vector<maestro::Control> log;
  std::vector<maestro::ServoStatus> servos = std::vector<maestro::ServoStatus>(24);
};

class FakeDevice : public UsbDevice {
 public:
  explicit FakeDevice(std::shared_ptr<MaestroState> s) : s_(std::move(s)) {}
  UsbStatus Transfer(const maestro::Control& c, std::vector<uint8_t>* in) override {
    MaestroState& s = *s_;
    if (!s.present) return UsbStatus::kNoDevice;
    if (s.unplug_after == 0) {
      s.present = false;
      s.unplug_after = -1;
      return UsbStatus::kNoDevice;
    }
    if (s.unplug_after > 0) --s.unplug_after;
    s.log.push_back(c);
    const int channels = maestro::Channels(s.model);
    if (c.request == maestro::kSetTarget && c.index < channels) {
      s.servos[c.index].target = c.value;
      if (s.servos[c.index].position == 0) s.servos[c.index].position = c.value;  // first pulse: there at once
    } else if (c.request == maestro::kSetServoVariable) {
      const int ch = c.index & 0x7f;
      if (c.index & 0x80)
        s.servos[static_cast<size_t>(ch)].acceleration = static_cast<uint8_t>(c.value);
      else
        s.servos[static_cast<size_t>(ch)].speed = c.value;
    } else if (c.request_type == maestro::kDeviceToHost) {
      // Every read is 10 ms of the device's time: each position moves `speed` towards its target.
      for (int i = 0; i < channels && !s.stuck; ++i) {
        auto& v = s.servos[static_cast<size_t>(i)];
        const int step = v.speed == 0 ? 65535 : v.speed;
        const int d = static_cast<int>(v.target) - static_cast<int>(v.position);
        v.position = static_cast<uint16_t>(v.position + std::clamp(d, -step, step));
      }
      in->assign(c.length, 0);
      const size_t offset = s.model == maestro::Model::kMicro6 ? maestro::kMicroVariablesBytes : 0;
      for (int i = 0; i < channels; ++i) {
        const auto& v = s.servos[static_cast<size_t>(i)];
        uint8_t* p = in->data() + offset + static_cast<size_t>(i) * maestro::kServoStatusBytes;
        p[0] = static_cast<uint8_t>(v.position & 0xff);
        p[1] = static_cast<uint8_t>(v.position >> 8);
        p[2] = static_cast<uint8_t>(v.target & 0xff);
        p[3] = static_cast<uint8_t>(v.target >> 8);
        p[4] = static_cast<uint8_t>(v.speed & 0xff);
        p[5] = static_cast<uint8_t>(v.speed >> 8);
        p[6] = v.acceleration;
      }
    }
    return UsbStatus::kOk;
  }

 private:
  std::shared_ptr<MaestroState> s_;
};

class FakeBus : public UsbBus {
 public:
  explicit FakeBus(std::shared_ptr<MaestroState> s) : s_(std::move(s)) {}
  std::vector<UsbDeviceInfo> List() override {
    std::vector<UsbDeviceInfo> out;
    out.push_back({0x046d, 0x0825, 1, 2, "", UsbStatus::kOk});  // a webcam: not a Maestro
    if (!s_->present) return out;
    UsbDeviceInfo d{maestro::kVendorId, maestro::ProductId(s_->model), 1, 7, s_->serial, UsbStatus::kOk};
    if (s_->access_denied) {
      d.serial.clear();
      d.open_status = UsbStatus::kAccess;
    }
    out.push_back(d);
    return out;
  }
  std::unique_ptr<UsbDevice> Open(const UsbDeviceInfo& d, UsbStatus* status) override {
    if (!s_->present || d.vendor != maestro::kVendorId) {
      *status = UsbStatus::kNoDevice;
      return nullptr;
    }
    if (s_->access_denied) {
      *status = UsbStatus::kAccess;
      return nullptr;
    }
    *status = UsbStatus::kOk;
    return std::make_unique<FakeDevice>(s_);
  }

 private:
  std::shared_ptr<MaestroState> s_;
};

}  // namespace saccade::fake
