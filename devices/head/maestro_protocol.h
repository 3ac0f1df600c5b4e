#pragma once
// The USB protocol of the Pololu Maestro servo controllers (Micro Maestro 6, Mini Maestro 12, 18
// and 24), kept pure: each command is a control transfer described by value, each answer is
// decoded from its bytes, so that both are unit-tested without a device. The layout is the one
// Pololu publishes (Maestro user's guide and its USB SDK): vendor requests on the default
// control pipe,
//
//   set target        bmRequestType 0x40, bRequest 0x85, wValue target (quarter-µs), wIndex channel
//   set speed         0x40, 0x84 (set servo variable), wValue speed, wIndex channel
//   set acceleration  0x40, 0x84, wValue acceleration, wIndex channel | 0x80
//   clear errors      0x40, 0x86
//   get positions     Micro Maestro: 0xC0, 0x83 (get variables): 98 bytes of variables, then one
//                     7-byte servo status per channel; Mini Maestro: 0xC0, 0x87 (get servo
//                     settings): one servo status per channel
//   servo status      little endian: position u16, target u16, speed u16, acceleration u8
//
// Units: targets and positions in quarter-microseconds of pulse width; speed in quarter-µs per
// 10 ms; acceleration in quarter-µs per 10 ms per 80 ms; 0 means no limit.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace saccade::maestro {

constexpr uint16_t kVendorId = 0x1ffb;  // Pololu Corporation

enum class Model { kMicro6, kMini12, kMini18, kMini24 };

/// The model with this USB product id (0x0089, 0x008a, 0x008b, 0x008c), if it is a Maestro.
std::optional<Model> ModelFromProduct(uint16_t product_id);
uint16_t ProductId(Model model);
int Channels(Model model);
const char* ModelName(Model model);  ///< "Micro Maestro 6", "Mini Maestro 12", ...

enum Request : uint8_t {
  kGetVariables = 0x83,
  kSetServoVariable = 0x84,
  kSetTarget = 0x85,
  kClearErrors = 0x86,
  kGetServoSettings = 0x87,
};
constexpr uint8_t kHostToDevice = 0x40;  // vendor request, device recipient, OUT
constexpr uint8_t kDeviceToHost = 0xC0;  // vendor request, device recipient, IN

/// One control transfer: the setup packet, and for an IN transfer the bytes to read.
struct Control {
  uint8_t request_type = kHostToDevice;
  uint8_t request = 0;
  uint16_t value = 0;
  uint16_t index = 0;
  uint16_t length = 0;  ///< bytes read (IN); 0 for the commands
  bool operator==(const Control&) const = default;
};

/// Commands. A channel outside the model's channels or a value out of range throws
/// std::invalid_argument.
Control SetTarget(Model model, int channel, uint16_t quarter_us);
Control SetSpeed(Model model, int channel, uint16_t speed);
Control SetAcceleration(Model model, int channel, uint8_t acceleration);
Control ClearErrors();
/// Reads the status of every channel (see ParseServoStatus).
Control GetServoStatus(Model model);

struct ServoStatus {
  uint16_t position = 0;  ///< quarter-µs; 0: the channel sends no pulses
  uint16_t target = 0;
  uint16_t speed = 0;
  uint8_t acceleration = 0;
  bool operator==(const ServoStatus&) const = default;
};
constexpr size_t kServoStatusBytes = 7;
constexpr size_t kMicroVariablesBytes = 98;  // before the Micro Maestro's servo statuses

/// Decodes GetServoStatus's answer; throws std::runtime_error when it is shorter than the model's
/// layout (a truncated transfer).
std::vector<ServoStatus> ParseServoStatus(Model model, const std::vector<uint8_t>& bytes);

/// Pulse width conversions. Targets are whole quarter-µs from 0 to 65535.
uint16_t QuarterMicroseconds(double microseconds);
double Microseconds(uint16_t quarter_us);
/// A speed limit of `us_per_second` µs of pulse width per second in the Maestro's units
/// (quarter-µs per 10 ms), rounded up so that the limit is never slower than asked; at least 1
/// (0 would mean no limit), at most 65535.
uint16_t SpeedUnits(double us_per_second);

}  // namespace saccade::maestro
