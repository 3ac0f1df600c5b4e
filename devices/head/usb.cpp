#include "devices/head/usb.h"

namespace saccade {

const char* UsbStatusName(UsbStatus status) {
  switch (status) {
    case UsbStatus::kOk:
      return "ok";
    case UsbStatus::kNoDevice:
      return "the device is gone (unplugged?)";
    case UsbStatus::kAccess:
      return "permission denied";
    case UsbStatus::kBusy:
      return "the device is busy (another program has it open)";
    case UsbStatus::kTimeout:
      return "the device did not answer in time";
    case UsbStatus::kPipe:
      return "the device refused the request (pipe stall)";
    case UsbStatus::kIo:
      return "input/output error";
    case UsbStatus::kOther:
      return "USB error";
  }
  return "?";
}

std::string UsbDeviceInfo::Where() const { return "bus " + std::to_string(bus) + " device " + std::to_string(address); }

}  // namespace saccade
