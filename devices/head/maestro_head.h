#pragma once
// A real head driven by a Pololu Maestro servo controller over USB (HeadActuator): each joint is
// one servo channel, its angle a pulse width (neutral + radians x µs-per-radian, from the device
// file). A move sets each channel's speed from the joint's velocity limit, sends the targets and
// reads the positions back until every channel is there. Faults are reported, never thrown from
// a move: no controller on the bus, permission denied (with how to install the udev rule), a
// controller unplugged in the middle of a move (the move fails as a fault and the head is
// opened again at the next one), a move that does not finish in time.

#include <array>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "devices/head/maestro_protocol.h"
#include "devices/head/usb.h"
#include "engine/geometry/head_model.h"
#include "engine/session/ports.h"

namespace saccade {

/// How one joint is wired: its channel and its pulse widths.
struct ServoJoint {
  int channel = -1;                    ///< -1: the joint is not driven (it stays at `fixed`)
  double neutral_us = 1500;            ///< pulse width at 0 rad
  double us_per_radian = 636.62;       ///< signed: a negative value turns the other way
  double min_us = 992, max_us = 2000;  ///< the servo's safe pulse range
  double fixed = 0;                    ///< rad, for a joint with no channel
  uint8_t acceleration = 0;            ///< Maestro units; 0: none
};

struct MaestroOptions {
  std::string serial;  ///< the controller's serial number; "" takes the only Maestro on the bus
  std::array<ServoJoint, kNumJoints> joints{};
  std::chrono::milliseconds move_timeout{3000};  ///< a move that has not arrived by then is a fault
  std::chrono::milliseconds poll{10};            ///< between reads of the positions
  void Check() const;                            ///< throws std::invalid_argument naming the joint
};

/// The udev rule shipped in packaging/ and how to install it (for permission-denied messages).
std::string UdevHint();

class MaestroHead : public HeadActuator {
 public:
  /// Opens the controller and reads where the servos are; throws std::runtime_error with the
  /// reason (none found, permission denied, another model than the channels need) when it cannot.
  MaestroHead(UsbBus& bus, const HeadModel& model, MaestroOptions options);
  JointState State() const override { return state_; }
  const std::array<JointLimit, kNumJoints>& Limits() const override { return limits_; }
  HeadMoveResult MoveTo(const JointState& target) override;
  std::string Describe() const;  ///< "Mini Maestro 12, serial 00123456 (bus 1 device 7)"
  bool Connected() const { return device_ != nullptr; }

  /// Pulse width (µs) of joint j at `radians`, and back.
  double PulseUs(int joint, double radians) const;
  double Radians(int joint, double pulse_us) const;

 private:
  /// Finds and opens the controller; "" when it is open, else why not.
  std::string Connect();
  std::string Fault(UsbStatus status, const std::string& doing);

  UsbBus& bus_;
  MaestroOptions options_;
  std::array<JointLimit, kNumJoints> limits_{};
  JointState state_{};
  std::unique_ptr<UsbDevice> device_;
  UsbDeviceInfo info_;
  maestro::Model model_ = maestro::Model::kMini12;
};

}  // namespace saccade
