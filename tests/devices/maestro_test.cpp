// The Pololu Maestro head controller: the protocol's bytes against the published command layout,
// and the head over a fake USB bus that fails on purpose.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>

#include "devices/head/maestro_head.h"
#include "devices/head/maestro_protocol.h"
#include "tests/devices/fake_maestro.h"

namespace saccade {
namespace {

using maestro::Control;
using maestro::Model;

TEST(MaestroProtocol, CommandsAreTheVendorRequestsOfThePublishedLayout) {
  // Set target: bmRequestType 0x40, bRequest 0x85, wValue = target in quarter-µs, wIndex = channel.
  EXPECT_EQ(maestro::SetTarget(Model::kMini12, 3, 6000), (Control{0x40, 0x85, 6000, 3, 0}));
  // Set speed and acceleration: bRequest 0x84; acceleration sets bit 7 of wIndex.
  EXPECT_EQ(maestro::SetSpeed(Model::kMini18, 17, 51), (Control{0x40, 0x84, 51, 17, 0}));
  EXPECT_EQ(maestro::SetAcceleration(Model::kMicro6, 5, 4), (Control{0x40, 0x84, 4, 0x85, 0}));
  EXPECT_EQ(maestro::ClearErrors(), (Control{0x40, 0x86, 0, 0, 0}));
  // Positions: the Micro Maestro's variables (98 bytes) then 6 servo statuses of 7 bytes; the
  // Mini Maestros' servo settings, 7 bytes per channel.
  EXPECT_EQ(maestro::GetServoStatus(Model::kMicro6), (Control{0xC0, 0x83, 0, 0, 98 + 6 * 7}));
  EXPECT_EQ(maestro::GetServoStatus(Model::kMini12), (Control{0xC0, 0x87, 0, 0, 12 * 7}));
  EXPECT_EQ(maestro::GetServoStatus(Model::kMini24), (Control{0xC0, 0x87, 0, 0, 24 * 7}));
  // A channel the model does not have is refused.
  EXPECT_THROW(maestro::SetTarget(Model::kMicro6, 6, 6000), std::invalid_argument);
  EXPECT_THROW(maestro::SetSpeed(Model::kMini12, -1, 1), std::invalid_argument);
}

TEST(MaestroProtocol, ModelsAreKnownByTheirProductIds) {
  EXPECT_EQ(maestro::kVendorId, 0x1ffb);
  EXPECT_EQ(maestro::ModelFromProduct(0x0089), Model::kMicro6);
  EXPECT_EQ(maestro::ModelFromProduct(0x008a), Model::kMini12);
  EXPECT_EQ(maestro::ModelFromProduct(0x008b), Model::kMini18);
  EXPECT_EQ(maestro::ModelFromProduct(0x008c), Model::kMini24);
  EXPECT_FALSE(maestro::ModelFromProduct(0x0825).has_value());
  for (Model m : {Model::kMicro6, Model::kMini12, Model::kMini18, Model::kMini24})
    EXPECT_EQ(maestro::ModelFromProduct(maestro::ProductId(m)), m);
  EXPECT_EQ(maestro::Channels(Model::kMini18), 18);
}

TEST(MaestroProtocol, TheShippedUdevRuleCoversEveryModel) {
  // systemd's 73-seat-late.rules turns TAG+="uaccess" into an ACL; a rule that sorts after it
  // tags the device too late, and the user at the desk gets no access.
  const std::string file_name = std::filesystem::path(SACCADE_UDEV_RULES).filename().string();
  ASSERT_TRUE(std::isdigit(static_cast<unsigned char>(file_name[0])) &&
              std::isdigit(static_cast<unsigned char>(file_name[1])))
      << file_name;
  EXPECT_LT(std::stoi(file_name.substr(0, 2)), 73) << file_name;
  std::ifstream in(SACCADE_UDEV_RULES);
  ASSERT_TRUE(in) << SACCADE_UDEV_RULES;
  std::set<uint16_t> covered;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    EXPECT_NE(line.find("ATTRS{idVendor}==\"1ffb\""), std::string::npos) << line;
    const auto at = line.find("ATTRS{idProduct}==\"");
    ASSERT_NE(at, std::string::npos) << line;
    covered.insert(static_cast<uint16_t>(std::stoi(line.substr(at + 19, 4), nullptr, 16)));
    EXPECT_NE(line.find("TAG+=\"uaccess\""), std::string::npos) << line;
  }
  for (Model m : {Model::kMicro6, Model::kMini12, Model::kMini18, Model::kMini24})
    EXPECT_TRUE(covered.count(maestro::ProductId(m))) << maestro::ModelName(m);
  EXPECT_NE(UdevHint().find("packaging/udev/70-saccade.rules"), std::string::npos);
}

TEST(MaestroProtocol, ServoStatusIsDecodedLittleEndianAtTheModelsOffset) {
  // Mini Maestro 12: channel 0 at position 6000 (0x1770), target 7000 (0x1b58), speed 300 (0x012c),
  // acceleration 9; channel 11 at 4000 (0x0fa0).
  std::vector<uint8_t> mini(12 * 7, 0);
  const uint8_t ch0[7] = {0x70, 0x17, 0x58, 0x1b, 0x2c, 0x01, 9};
  std::copy(ch0, ch0 + 7, mini.begin());
  mini[77] = 0xa0;
  mini[78] = 0x0f;
  const auto s = maestro::ParseServoStatus(Model::kMini12, mini);
  ASSERT_EQ(s.size(), 12u);
  EXPECT_EQ(s[0], (maestro::ServoStatus{6000, 7000, 300, 9}));
  EXPECT_EQ(s[11].position, 4000);
  EXPECT_EQ(s[5].position, 0);
  // Micro Maestro: the same status after the 98 bytes of variables.
  std::vector<uint8_t> micro(98 + 6 * 7, 0xee);
  std::fill(micro.begin() + 98, micro.end(), 0);
  std::copy(ch0, ch0 + 7, micro.begin() + 98 + 2 * 7);
  const auto m = maestro::ParseServoStatus(Model::kMicro6, micro);
  ASSERT_EQ(m.size(), 6u);
  EXPECT_EQ(m[2], (maestro::ServoStatus{6000, 7000, 300, 9}));
  EXPECT_EQ(m[0].position, 0) << "the variables before the statuses are not read as a servo";
  // A truncated answer is an error, not garbage.
  micro.resize(100);
  EXPECT_THROW(maestro::ParseServoStatus(Model::kMicro6, micro), std::runtime_error);
}

TEST(MaestroProtocol, UnitsAreQuarterMicrosecondsAndQuarterMicrosecondsPer10Ms) {
  EXPECT_EQ(maestro::QuarterMicroseconds(1500), 6000);
  EXPECT_EQ(maestro::QuarterMicroseconds(992.1), 3968);
  EXPECT_DOUBLE_EQ(maestro::Microseconds(6001), 1500.25);
  EXPECT_THROW(maestro::QuarterMicroseconds(-1), std::invalid_argument);
  EXPECT_THROW(maestro::QuarterMicroseconds(20000), std::invalid_argument);
  // 1000 µs/s = 4000 quarter-µs/s = 40 per 10 ms; a limit is rounded up, never to 0 (no limit).
  EXPECT_EQ(maestro::SpeedUnits(1000), 40);
  EXPECT_EQ(maestro::SpeedUnits(1001), 41);
  EXPECT_EQ(maestro::SpeedUnits(0.01), 1);
  EXPECT_THROW(maestro::SpeedUnits(0), std::invalid_argument);
}

struct MaestroRig {
  Head head = LoadHead(DefaultHeadDirectory());
  std::shared_ptr<fake::MaestroState> state = std::make_shared<fake::MaestroState>();
  fake::FakeBus bus{state};
  MaestroOptions options;
  MaestroRig() {
    for (int j = 0; j < kNumJoints; ++j) options.joints[static_cast<size_t>(j)].channel = j;
    options.joints[6].us_per_radian = -636.62;  // the right eye's servo turns the other way
    options.poll = std::chrono::milliseconds(0);
    for (auto& servo : state->servos) servo.position = servo.target = 6000;  // at neutral (1500 µs)
  }
};

TEST(MaestroHead, MovesEveryJointsChannelAndReadsWhereItArrived) {
  MaestroRig rig;
  MaestroHead head(rig.bus, rig.head.model, rig.options);
  EXPECT_TRUE(head.Connected());
  EXPECT_NE(head.Describe().find("Mini Maestro 12, serial 00012345 (bus 1 device 7)"), std::string::npos)
      << head.Describe();
  // Limits: the head model's, narrowed to the pulse range 992-2000 µs.
  EXPECT_NEAR(head.Limits()[0].upper, std::min(rig.head.model.limits()[0].upper, 500 / 636.62), 1e-9);
  const JointState target = {0.2, -0.1, 0.3, 0.05, 0.1, -0.2, 0.15};
  rig.state->log.clear();
  const HeadMoveResult r = head.MoveTo(target);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_FALSE(r.fault);
  for (int j = 0; j < kNumJoints; ++j) {
    // Quantised to a quarter-µs: 1 / (4 x 636.62) rad.
    EXPECT_NEAR(r.reached[static_cast<size_t>(j)], target[static_cast<size_t>(j)], 0.5 / (4 * 636.62)) << j;
    const uint16_t q = maestro::QuarterMicroseconds(head.PulseUs(j, target[static_cast<size_t>(j)]));
    EXPECT_EQ(rig.state->servos[static_cast<size_t>(j)].target, q) << j;
  }
  EXPECT_EQ(rig.state->servos[6].target, maestro::QuarterMicroseconds(1500 - 636.62 * 0.15));
  // Each channel got its speed (from the joint's velocity limit) before its target.
  const double v = rig.head.model.limits()[0].velocity;
  ASSERT_GE(rig.state->log.size(), 3u);
  EXPECT_EQ(rig.state->log[0], maestro::SetSpeed(Model::kMini12, 0, maestro::SpeedUnits(v * 636.62)));
  EXPECT_EQ(rig.state->log[1], maestro::SetAcceleration(Model::kMini12, 0, 0));
  EXPECT_EQ(rig.state->log[2], maestro::SetTarget(Model::kMini12, 0, rig.state->servos[0].target));
  EXPECT_EQ(head.State(), r.reached);
}

TEST(MaestroHead, ATargetOutsideTheLimitsIsRefusedNotAFault) {
  MaestroRig rig;
  MaestroHead head(rig.bus, rig.head.model, rig.options);
  rig.state->log.clear();
  JointState target{};
  target[5] = 1.0;  // eye pan: ±30°
  const HeadMoveResult r = head.MoveTo(target);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.fault);
  EXPECT_NE(r.error.find("left_eye_pan"), std::string::npos) << r.error;
  EXPECT_TRUE(rig.state->log.empty()) << "nothing was sent";
}

TEST(MaestroHead, NoControllerOrPermissionDeniedIsAClearError) {
  {
    MaestroRig rig;
    rig.state->present = false;
    try {
      MaestroHead head(rig.bus, rig.head.model, rig.options);
      FAIL() << "a head without its controller was made";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("not on the USB bus"), std::string::npos) << e.what();
    }
  }
  {
    MaestroRig rig;
    rig.state->access_denied = true;
    try {
      MaestroHead head(rig.bus, rig.head.model, rig.options);
      FAIL() << "opened without permission";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("permission denied"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("packaging/udev/70-saccade.rules"), std::string::npos) << e.what();
    }
  }
  {
    MaestroRig rig;
    rig.options.serial = "99999999";
    EXPECT_THROW(MaestroHead(rig.bus, rig.head.model, rig.options), std::runtime_error) << "another serial";
  }
  {
    MaestroRig rig;
    rig.state->model = Model::kMicro6;  // channels 0-5: the right eye's channel 6 is not there
    try {
      MaestroHead head(rig.bus, rig.head.model, rig.options);
      FAIL();
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("channel 6"), std::string::npos) << e.what();
    }
  }
}

TEST(MaestroHead, UnpluggedDuringAMoveIsAFaultAndItIsOpenedAgainWhenBack) {
  MaestroRig rig;
  MaestroHead head(rig.bus, rig.head.model, rig.options);
  const JointState start = head.State();
  JointState target = start;
  target[2] = 0.5;                      // a long neck yaw: several reads of the positions
  rig.state->unplug_after = 7 * 3 + 2;  // the 7 channels' commands, then 2 reads
  const HeadMoveResult r = head.MoveTo(target);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.fault);
  EXPECT_NE(r.error.find("gone"), std::string::npos) << r.error;
  EXPECT_FALSE(head.Connected());
  EXPECT_GT(r.reached[2], start[2]) << "it had started to move";
  EXPECT_LT(r.reached[2], 0.5);
  // Still unplugged: a fault that says it is not there.
  const HeadMoveResult gone = head.MoveTo(target);
  EXPECT_TRUE(gone.fault);
  EXPECT_NE(gone.error.find("not on the USB bus"), std::string::npos) << gone.error;
  // Plugged in again: the move goes on from where it is.
  rig.state->present = true;
  const HeadMoveResult back = head.MoveTo(target);
  ASSERT_TRUE(back.ok) << back.error;
  EXPECT_NEAR(back.reached[2], 0.5, 1e-3);
}

TEST(MaestroHead, ServosThatDoNotArriveInTimeAreAFault) {
  MaestroRig rig;
  rig.options.move_timeout = std::chrono::milliseconds(50);
  rig.options.poll = std::chrono::milliseconds(1);
  MaestroHead head(rig.bus, rig.head.model, rig.options);
  rig.state->stuck = true;
  JointState target = head.State();
  target[0] = 0.3;
  const HeadMoveResult r = head.MoveTo(target);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.fault);
  EXPECT_NE(r.error.find("did not reach"), std::string::npos) << r.error;
}

TEST(MaestroHead, OptionsAreChecked) {
  MaestroRig rig;
  MaestroOptions same = rig.options;
  same.joints[1].channel = 0;
  EXPECT_THROW(same.Check(), std::invalid_argument);
  MaestroOptions neutral = rig.options;
  neutral.joints[0].neutral_us = 3000;
  EXPECT_THROW(neutral.Check(), std::invalid_argument);
  MaestroOptions zero = rig.options;
  zero.joints[0].us_per_radian = 0;
  EXPECT_THROW(zero.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace saccade
