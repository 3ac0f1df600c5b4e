#include "devices/head/maestro_protocol.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace saccade::maestro {

namespace {
struct ModelInfo {
  Model model;
  uint16_t product_id;
  int channels;
  const char* name;
};
constexpr ModelInfo kModels[] = {{Model::kMicro6, 0x0089, 6, "Micro Maestro 6"},
                                 {Model::kMini12, 0x008a, 12, "Mini Maestro 12"},
                                 {Model::kMini18, 0x008b, 18, "Mini Maestro 18"},
                                 {Model::kMini24, 0x008c, 24, "Mini Maestro 24"}};
const ModelInfo& Info(Model model) {
  for (const ModelInfo& m : kModels)
    if (m.model == model) return m;
  throw std::invalid_argument("maestro: unknown model");
}
}  // namespace

std::optional<Model> ModelFromProduct(uint16_t product_id) {
  for (const ModelInfo& m : kModels)
    if (m.product_id == product_id) return m.model;
  return std::nullopt;
}

uint16_t ProductId(Model model) { return Info(model).product_id; }
int Channels(Model model) { return Info(model).channels; }
const char* ModelName(Model model) { return Info(model).name; }

namespace {

uint16_t CheckedChannel(Model model, int channel) {
  if (channel < 0 || channel >= Channels(model))
    throw std::invalid_argument(std::string("maestro: channel ") + std::to_string(channel) + " does not exist on a " +
                                ModelName(model) + " (channels 0-" + std::to_string(Channels(model) - 1) + ")");
  return static_cast<uint16_t>(channel);
}

uint16_t Le16(const std::vector<uint8_t>& b, size_t at) {
  return static_cast<uint16_t>(b[at] | (static_cast<uint16_t>(b[at + 1]) << 8));
}

}  // namespace

Control SetTarget(Model model, int channel, uint16_t quarter_us) {
  return {kHostToDevice, kSetTarget, quarter_us, CheckedChannel(model, channel), 0};
}

Control SetSpeed(Model model, int channel, uint16_t speed) {
  return {kHostToDevice, kSetServoVariable, speed, CheckedChannel(model, channel), 0};
}

Control SetAcceleration(Model model, int channel, uint8_t acceleration) {
  return {kHostToDevice, kSetServoVariable, acceleration, static_cast<uint16_t>(CheckedChannel(model, channel) | 0x80),
          0};
}

Control ClearErrors() { return {kHostToDevice, kClearErrors, 0, 0, 0}; }

Control GetServoStatus(Model model) {
  const auto servos = static_cast<uint16_t>(Channels(model) * kServoStatusBytes);
  if (model == Model::kMicro6)
    return {kDeviceToHost, kGetVariables, 0, 0, static_cast<uint16_t>(kMicroVariablesBytes + servos)};
  return {kDeviceToHost, kGetServoSettings, 0, 0, servos};
}

std::vector<ServoStatus> ParseServoStatus(Model model, const std::vector<uint8_t>& bytes) {
  const size_t offset = model == Model::kMicro6 ? kMicroVariablesBytes : 0;
  const auto n = static_cast<size_t>(Channels(model));
  const size_t need = offset + n * kServoStatusBytes;
  if (bytes.size() < need)
    throw std::runtime_error(std::string("maestro: the ") + ModelName(model) + " answered " +
                             std::to_string(bytes.size()) + " bytes of servo status, " + std::to_string(need) +
                             " expected");
  std::vector<ServoStatus> out(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t at = offset + i * kServoStatusBytes;
    out[i] = {Le16(bytes, at), Le16(bytes, at + 2), Le16(bytes, at + 4), bytes[at + 6]};
  }
  return out;
}

uint16_t QuarterMicroseconds(double microseconds) {
  const double q = std::round(4 * microseconds);
  if (!(q >= 0 && q <= 65535))
    throw std::invalid_argument("maestro: a pulse of " + std::to_string(microseconds) + " us is out of range");
  return static_cast<uint16_t>(q);
}

double Microseconds(uint16_t quarter_us) { return quarter_us / 4.0; }

uint16_t SpeedUnits(double us_per_second) {
  if (!(us_per_second > 0)) throw std::invalid_argument("maestro: a speed limit must be > 0 us/s");
  const double units = std::ceil(us_per_second * 4 / 100);  // quarter-µs per 10 ms
  return static_cast<uint16_t>(std::clamp(units, 1.0, 65535.0));
}

}  // namespace saccade::maestro
