// UsbBus over libusb-1.0.
#include <libusb.h>

#include <stdexcept>

#include "devices/head/usb.h"

namespace saccade {

namespace {

UsbStatus FromLibusb(int code) {
  switch (code) {
    case LIBUSB_SUCCESS:
      return UsbStatus::kOk;
    case LIBUSB_ERROR_NO_DEVICE:
    case LIBUSB_ERROR_NOT_FOUND:
      return UsbStatus::kNoDevice;
    case LIBUSB_ERROR_ACCESS:
      return UsbStatus::kAccess;
    case LIBUSB_ERROR_BUSY:
      return UsbStatus::kBusy;
    case LIBUSB_ERROR_TIMEOUT:
      return UsbStatus::kTimeout;
    case LIBUSB_ERROR_PIPE:
      return UsbStatus::kPipe;
    case LIBUSB_ERROR_IO:
      return UsbStatus::kIo;
    default:
      return code >= 0 ? UsbStatus::kOk : UsbStatus::kOther;
  }
}

class LibusbDevice : public UsbDevice {
 public:
  explicit LibusbDevice(libusb_device_handle* handle) : handle_(handle) {}
  ~LibusbDevice() override { libusb_close(handle_); }
  LibusbDevice(const LibusbDevice&) = delete;
  LibusbDevice& operator=(const LibusbDevice&) = delete;
  UsbStatus Transfer(const maestro::Control& c, std::vector<uint8_t>* in) override {
    constexpr unsigned kTimeoutMs = 500;
    std::vector<uint8_t> buffer(c.length);
    const int r = libusb_control_transfer(handle_, c.request_type, c.request, c.value, c.index,
                                          buffer.empty() ? nullptr : buffer.data(), c.length, kTimeoutMs);
    if (r < 0) return FromLibusb(r);
    if (in && (c.request_type & 0x80)) {
      buffer.resize(static_cast<size_t>(r));
      *in = std::move(buffer);
    }
    return UsbStatus::kOk;
  }

 private:
  libusb_device_handle* handle_;
};

class LibusbBus : public UsbBus {
 public:
  LibusbBus() {
    const int r = libusb_init(&context_);
    if (r != 0) throw std::runtime_error(std::string("libusb could not start: ") + libusb_error_name(r));
  }
  ~LibusbBus() override { libusb_exit(context_); }
  LibusbBus(const LibusbBus&) = delete;
  LibusbBus& operator=(const LibusbBus&) = delete;

  std::vector<UsbDeviceInfo> List() override {
    std::vector<UsbDeviceInfo> out;
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(context_, &list);
    for (ssize_t i = 0; i < n; ++i) {
      libusb_device_descriptor d{};
      if (libusb_get_device_descriptor(list[i], &d) != 0) continue;
      UsbDeviceInfo info;
      info.vendor = d.idVendor;
      info.product = d.idProduct;
      info.bus = libusb_get_bus_number(list[i]);
      info.address = libusb_get_device_address(list[i]);
      if (d.iSerialNumber != 0 && info.vendor == maestro::kVendorId) {
        libusb_device_handle* h = nullptr;
        const int r = libusb_open(list[i], &h);
        info.open_status = FromLibusb(r);
        if (r == 0) {
          unsigned char serial[128] = {};
          const int len = libusb_get_string_descriptor_ascii(h, d.iSerialNumber, serial, sizeof serial);
          if (len > 0) info.serial.assign(reinterpret_cast<const char*>(serial), static_cast<size_t>(len));
          libusb_close(h);
        }
      }
      out.push_back(info);
    }
    if (list) libusb_free_device_list(list, 1);
    return out;
  }

  std::unique_ptr<UsbDevice> Open(const UsbDeviceInfo& device, UsbStatus* status) override {
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(context_, &list);
    std::unique_ptr<UsbDevice> out;
    *status = UsbStatus::kNoDevice;
    for (ssize_t i = 0; i < n && !out; ++i) {
      if (libusb_get_bus_number(list[i]) != device.bus || libusb_get_device_address(list[i]) != device.address)
        continue;
      libusb_device_handle* h = nullptr;
      const int r = libusb_open(list[i], &h);
      *status = FromLibusb(r);
      if (r == 0) out = std::make_unique<LibusbDevice>(h);
    }
    if (list) libusb_free_device_list(list, 1);
    return out;
  }

 private:
  libusb_context* context_ = nullptr;
};

}  // namespace

std::unique_ptr<UsbBus> MakeLibusbBus() { return std::make_unique<LibusbBus>(); }

}  // namespace saccade
