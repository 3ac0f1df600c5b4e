#pragma once
// The USB transport a head controller talks through, as an interface: the libusb implementation
// (libusb_bus.h) for real devices, and fakes in the tests that fail on purpose (no device,
// permission denied, a device unplugged in the middle of a move).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "devices/head/maestro_protocol.h"

namespace saccade {

enum class UsbStatus { kOk, kNoDevice, kAccess, kBusy, kTimeout, kPipe, kIo, kOther };
const char* UsbStatusName(UsbStatus status);  ///< e.g. "the device is gone (unplugged?)"

/// A device found on the bus.
struct UsbDeviceInfo {
  uint16_t vendor = 0, product = 0;
  int bus = 0, address = 0;
  std::string serial;  ///< "" when it could not be read
  /// Why the device could not be opened to read its serial number (kOk when it could).
  UsbStatus open_status = UsbStatus::kOk;
  std::string Where() const;  ///< "bus 1 device 7"
};

/// An opened device: control transfers on its default pipe.
class UsbDevice {
 public:
  virtual ~UsbDevice() = default;
  /// OUT transfers send nothing (`in` is ignored); IN transfers fill `in` with what was read.
  virtual UsbStatus Transfer(const maestro::Control& control, std::vector<uint8_t>* in) = 0;
};

class UsbBus {
 public:
  virtual ~UsbBus() = default;
  virtual std::vector<UsbDeviceInfo> List() = 0;
  /// Opens a device that List() returned; null with the status when it cannot.
  virtual std::unique_ptr<UsbDevice> Open(const UsbDeviceInfo& device, UsbStatus* status) = 0;
};

/// The system's USB bus through libusb; throws std::runtime_error when libusb cannot start.
std::unique_ptr<UsbBus> MakeLibusbBus();

}  // namespace saccade
