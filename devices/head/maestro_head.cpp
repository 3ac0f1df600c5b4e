#include "devices/head/maestro_head.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace saccade {

void MaestroOptions::Check() const {
  for (int j = 0; j < kNumJoints; ++j) {
    const ServoJoint& s = joints[static_cast<size_t>(j)];
    const std::string name = "head controller: joint " + JointNames()[static_cast<size_t>(j)];
    if (s.channel < -1 || s.channel > 23) throw std::invalid_argument(name + ": channel must be 0-23 (or -1: none)");
    if (s.channel < 0) continue;
    if (!(std::abs(s.us_per_radian) > 1))
      throw std::invalid_argument(name + ": us_per_radian must be nonzero (|x| > 1)");
    if (!(s.min_us > 0 && s.min_us < s.max_us && s.max_us < 16000))
      throw std::invalid_argument(name + ": needs 0 < min_us < max_us < 16000");
    if (!(s.neutral_us >= s.min_us && s.neutral_us <= s.max_us))
      throw std::invalid_argument(name + ": neutral_us must be within [min_us, max_us]");
    for (int k = 0; k < j; ++k)
      if (joints[static_cast<size_t>(k)].channel == s.channel)
        throw std::invalid_argument(name + ": channel " + std::to_string(s.channel) + " is also " +
                                    JointNames()[static_cast<size_t>(k)] + "'s");
  }
  if (move_timeout.count() <= 0) throw std::invalid_argument("head controller: move_timeout must be > 0");
  if (poll.count() < 0) throw std::invalid_argument("head controller: poll must be >= 0");
}

std::string UdevHint() {
  return "install the udev rule shipped with Saccade and plug the controller in again: sudo cp "
         "packaging/udev/70-saccade.rules /etc/udev/rules.d/ && sudo udevadm control --reload-rules && sudo "
         "udevadm trigger (or, once installed from the .deb, it is in /usr/lib/udev/rules.d already)";
}

MaestroHead::MaestroHead(UsbBus& bus, const HeadModel& model, MaestroOptions options)
    : bus_(bus), options_(std::move(options)) {
  options_.Check();
  // The limits: the head model's, narrowed to what each servo's pulse range reaches.
  for (int j = 0; j < kNumJoints; ++j) {
    JointLimit l = model.limits()[static_cast<size_t>(j)];
    const ServoJoint& s = options_.joints[static_cast<size_t>(j)];
    if (s.channel < 0) {
      l.lower = l.upper = s.fixed;
    } else {
      const double a = Radians(j, s.min_us), b = Radians(j, s.max_us);
      l.lower = std::max(l.lower, std::min(a, b));
      l.upper = std::min(l.upper, std::max(a, b));
      if (!(l.lower < l.upper))
        throw std::invalid_argument("head controller: joint " + JointNames()[static_cast<size_t>(j)] +
                                    ": its pulse range does not overlap its limits in the head description");
    }
    limits_[static_cast<size_t>(j)] = l;
    state_[static_cast<size_t>(j)] = std::clamp(s.channel < 0 ? s.fixed : 0.0, l.lower, l.upper);
  }
  const std::string why = Connect();
  if (!why.empty()) throw std::runtime_error(why);
}

double MaestroHead::PulseUs(int joint, double radians) const {
  const ServoJoint& s = options_.joints[static_cast<size_t>(joint)];
  return s.neutral_us + s.us_per_radian * radians;
}

double MaestroHead::Radians(int joint, double pulse_us) const {
  const ServoJoint& s = options_.joints[static_cast<size_t>(joint)];
  return (pulse_us - s.neutral_us) / s.us_per_radian;
}

std::string MaestroHead::Describe() const {
  std::string d = std::string(maestro::ModelName(model_));
  if (!options_.serial.empty() || !info_.serial.empty())
    d += ", serial " + (info_.serial.empty() ? options_.serial : info_.serial);
  d += " (" + (device_ ? info_.Where() : std::string("not connected")) + ")";
  return d;
}

std::string MaestroHead::Fault(UsbStatus status, const std::string& doing) {
  std::string why = std::string("head controller ") + maestro::ModelName(model_) +
                    (info_.serial.empty() ? "" : " " + info_.serial) + ": " + UsbStatusName(status) + " while " + doing;
  if (status == UsbStatus::kAccess) why += "; " + UdevHint();
  if (status == UsbStatus::kNoDevice || status == UsbStatus::kIo || status == UsbStatus::kAccess)
    device_.reset();  // opened again at the next move, once it is back
  return why;
}

std::string MaestroHead::Connect() {
  if (device_) return "";
  std::vector<UsbDeviceInfo> found;
  for (const UsbDeviceInfo& d : bus_.List()) {
    if (d.vendor != maestro::kVendorId || !maestro::ModelFromProduct(d.product)) continue;
    if (!options_.serial.empty() && d.open_status == UsbStatus::kOk && d.serial != options_.serial) continue;
    found.push_back(d);
  }
  const std::string wanted =
      options_.serial.empty() ? std::string("a Pololu Maestro") : "the Pololu Maestro with serial " + options_.serial;
  if (found.empty())
    return "no head controller: " + wanted +
           " is not on the USB bus (is it plugged in and powered? `saccade devices "
           "list` shows what is connected)";
  if (found.size() > 1 && options_.serial.empty())
    return "head controller: " + std::to_string(found.size()) +
           " Pololu Maestros are connected: give the serial number of the head's in the device file";
  const UsbDeviceInfo& d = found.front();
  if (d.open_status == UsbStatus::kAccess)
    return "head controller: permission denied opening the Pololu Maestro on " + d.Where() + "; " + UdevHint();
  UsbStatus status = UsbStatus::kOk;
  auto device = bus_.Open(d, &status);
  if (!device)
    return "head controller: cannot open the Pololu Maestro on " + d.Where() + ": " + UsbStatusName(status) +
           (status == UsbStatus::kAccess ? "; " + UdevHint() : std::string());
  const maestro::Model model = *maestro::ModelFromProduct(d.product);
  for (int j = 0; j < kNumJoints; ++j) {
    const int c = options_.joints[static_cast<size_t>(j)].channel;
    if (c >= maestro::Channels(model))
      return std::string("head controller: joint ") + JointNames()[static_cast<size_t>(j)] + " is on channel " +
             std::to_string(c) + ", but the " + maestro::ModelName(model) + " on " + d.Where() + " has " +
             std::to_string(maestro::Channels(model)) + " channels";
  }
  model_ = model;
  info_ = d;
  device_ = std::move(device);
  // Where the servos are now (a channel that sends no pulse yet keeps the neutral posture).
  std::vector<uint8_t> bytes;
  const UsbStatus s = device_->Transfer(maestro::GetServoStatus(model_), &bytes);
  if (s != UsbStatus::kOk) return Fault(s, "reading the servo positions");
  try {
    const auto servos = maestro::ParseServoStatus(model_, bytes);
    for (int j = 0; j < kNumJoints; ++j) {
      const int c = options_.joints[static_cast<size_t>(j)].channel;
      if (c >= 0 && servos[static_cast<size_t>(c)].position != 0)
        state_[static_cast<size_t>(j)] = Radians(j, maestro::Microseconds(servos[static_cast<size_t>(c)].position));
    }
  } catch (const std::exception& e) {
    device_.reset();
    return std::string("head controller on ") + d.Where() + ": " + e.what();
  }
  return "";
}

HeadMoveResult MaestroHead::MoveTo(const JointState& target) {
  HeadMoveResult r;
  r.reached = state_;
  for (int j = 0; j < kNumJoints; ++j) {
    const JointLimit& l = limits_[static_cast<size_t>(j)];
    const double q = target[static_cast<size_t>(j)];
    if (!(q >= l.lower - 1e-9 && q <= l.upper + 1e-9)) {
      std::ostringstream why;
      why << "joint " << JointNames()[static_cast<size_t>(j)] << " target " << q << " rad is outside [" << l.lower
          << ", " << l.upper << "]";
      r.error = why.str();
      return r;  // refused, not a fault
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string why = Connect(); !why.empty()) {
    r.error = why;
    r.fault = true;
    return r;
  }
  // Speeds from the velocity limits, then the targets.
  std::array<uint16_t, kNumJoints> goal{};
  for (int j = 0; j < kNumJoints; ++j) {
    const ServoJoint& s = options_.joints[static_cast<size_t>(j)];
    if (s.channel < 0) continue;
    goal[static_cast<size_t>(j)] = maestro::QuarterMicroseconds(PulseUs(j, target[static_cast<size_t>(j)]));
    const double velocity = limits_[static_cast<size_t>(j)].velocity;
    const uint16_t speed = velocity > 0 ? maestro::SpeedUnits(velocity * std::abs(s.us_per_radian)) : 0;
    for (const maestro::Control& c :
         {maestro::SetSpeed(model_, s.channel, speed), maestro::SetAcceleration(model_, s.channel, s.acceleration),
          maestro::SetTarget(model_, s.channel, goal[static_cast<size_t>(j)])}) {
      if (const UsbStatus st = device_->Transfer(c, nullptr); st != UsbStatus::kOk) {
        r.error = Fault(st, "sending the move");
        r.fault = true;
        return r;
      }
    }
  }
  // Until every channel is there.
  for (;;) {
    std::vector<uint8_t> bytes;
    const UsbStatus st = device_->Transfer(maestro::GetServoStatus(model_), &bytes);
    if (st != UsbStatus::kOk) {
      r.error = Fault(st, "the head moved");
      r.fault = true;
      r.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return r;
    }
    std::vector<maestro::ServoStatus> servos;
    try {
      servos = maestro::ParseServoStatus(model_, bytes);
    } catch (const std::exception& e) {
      r.error = std::string("head controller: ") + e.what();
      r.fault = true;
      return r;
    }
    bool arrived = true;
    for (int j = 0; j < kNumJoints; ++j) {
      const ServoJoint& s = options_.joints[static_cast<size_t>(j)];
      if (s.channel < 0) continue;
      const maestro::ServoStatus& servo = servos[static_cast<size_t>(s.channel)];
      state_[static_cast<size_t>(j)] = Radians(j, maestro::Microseconds(servo.position));
      arrived = arrived && servo.position == goal[static_cast<size_t>(j)];
    }
    r.reached = state_;
    r.duration_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (arrived) {
      r.ok = true;
      return r;
    }
    if (std::chrono::steady_clock::now() - t0 > options_.move_timeout) {
      r.error = "head controller: the servos did not reach their targets within " +
                std::to_string(options_.move_timeout.count()) + " ms (is the servo power on?)";
      r.fault = true;
      return r;
    }
    std::this_thread::sleep_for(options_.poll);
  }
}

}  // namespace saccade
