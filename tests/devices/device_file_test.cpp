// The device file: a good one is read with its paths relative to it; each malformed one is
// refused with the file's name and what is wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "devices/real/device_file.h"
#include "devices/real/real_devices.h"
#include "tests/devices/fake_maestro.h"

namespace saccade {
namespace {

nlohmann::json GoodFile() {
  nlohmann::json cameras;
  int i = 0;
  for (CameraId c : kAllCameras) cameras[CameraName(c)] = {{"device", "/dev/video" + std::to_string(2 * i++)}};
  cameras["foveal_left"]["calibration"] = "calib/foveal_left.yml";
  cameras["peripheral_right"]["width"] = 640;
  cameras["peripheral_right"]["height"] = 480;
  return {{"format", "saccade-devices"},
          {"version", 1},
          {"base_pose", {{"position", {0, 0, 0.4}}, {"yaw", 0.1}}},
          {"cameras", cameras},
          {"sync", {{"tolerance_ms", 15}, {"timeout_ms", 500}}},
          {"head",
           {{"controller", "pololu-maestro"},
            {"serial", "00012345"},
            {"joints",
             {{"neck_pitch", {{"channel", 0}}},
              {"neck_yaw", {{"channel", 2}, {"us_per_radian", -600}}},
              {"left_eye_pan", {{"channel", 5}, {"neutral_us", 1450}}},
              {"right_eye_pan", {{"channel", 6}}}}}}}};
}

const DeviceCamera& StreamOf(const DeviceFile& f, CameraId c) {
  for (const DeviceCamera& s : f.streams)
    for (CameraId id : s.cameras)
      if (id == c) return s;
  throw std::runtime_error("no stream for " + CameraName(c));
}

std::string Write(const std::string& name, const std::string& text) {
  const std::string dir = ::testing::TempDir() + "/saccade_device_file_test";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(DeviceFile, AGoodFileIsReadWithItsPathsRelativeToIt) {
  const std::string path = Write("good.json", GoodFile().dump(1));
  const DeviceFile f = ReadDeviceFile(path);
  ASSERT_EQ(f.streams.size(), 4u);
  EXPECT_EQ(StreamOf(f, CameraId::kFovealRight).device.device, "/dev/video6");
  EXPECT_EQ(f.calibration[static_cast<size_t>(Index(CameraId::kFovealLeft))],
            (std::filesystem::path(path).parent_path() / "calib/foveal_left.yml").lexically_normal().string());
  EXPECT_EQ(StreamOf(f, CameraId::kPeripheralRight).device.width, 640);
  EXPECT_DOUBLE_EQ(f.capture.sync_tolerance_s, 0.015);
  EXPECT_EQ(f.maestro.serial, "00012345");
  EXPECT_EQ(f.maestro.joints[0].channel, 0);
  EXPECT_EQ(f.maestro.joints[1].channel, -1) << "neck_roll is not listed: no servo";
  EXPECT_DOUBLE_EQ(f.maestro.joints[2].us_per_radian, -600);
  EXPECT_DOUBLE_EQ(f.maestro.joints[5].neutral_us, 1450);
  EXPECT_NEAR(f.world_from_base.translation().z(), 0.4, 1e-12);
}

TEST(DeviceFile, AStereoCameraGivesAPairSideBySide) {
  nlohmann::json j = GoodFile();
  j["cameras"].erase("foveal_left");
  j["cameras"].erase("foveal_right");
  j["cameras"]["foveal"] = {{"device", "/dev/video4"},
                            {"layout", "side_by_side"},
                            {"width", 1280},
                            {"height", 480},
                            {"calibration_right", "right.yml"}};
  const DeviceFile f = ReadDeviceFile(Write("pair.json", j.dump()));
  ASSERT_EQ(f.streams.size(), 3u);
  const DeviceCamera& pair = StreamOf(f, CameraId::kFovealLeft);
  EXPECT_EQ(pair.cameras, (std::vector<CameraId>{CameraId::kFovealLeft, CameraId::kFovealRight}));
  EXPECT_EQ(pair.device.width, 1280);
  EXPECT_NE(f.calibration[static_cast<size_t>(Index(CameraId::kFovealRight))].find("right.yml"), std::string::npos);
  // Each half is checked against its camera's calibration (640x480 in the shipped description).
  j["cameras"]["foveal"].erase("calibration_right");
  EXPECT_NO_THROW(LoadDeviceHead(ReadDeviceFile(Write("pair.json", j.dump()))));
  j["cameras"]["foveal"]["width"] = 640;
  try {
    LoadDeviceHead(ReadDeviceFile(Write("pair.json", j.dump())));
    FAIL() << "a pair of 320-pixel halves passed for 640-pixel cameras";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("half of its pair's frame"), std::string::npos) << e.what();
  }
}

TEST(DeviceFile, AMalformedFileIsRefusedWithTheFileAndTheProblem) {
  struct Case {
    const char* what;
    std::function<void(nlohmann::json&)> spoil;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"not a device file", [](nlohmann::json& j) { j["format"] = "saccade-scene"; }, "\"format\""},
      {"a camera missing", [](nlohmann::json& j) { j["cameras"].erase("foveal_right"); },
       "\"foveal_right\" is missing"},
      {"a camera alone and in its pair",
       [](nlohmann::json& j) {
         j["cameras"]["foveal"] = {{"device", "/dev/video8"}, {"layout", "side_by_side"}};
       },
       "given twice"},
      {"a pair without its layout",
       [](nlohmann::json& j) {
         j["cameras"].erase("foveal_left");
         j["cameras"].erase("foveal_right");
         j["cameras"]["foveal"] = {{"device", "/dev/video8"}};
       },
       "side_by_side"},
      {"an unknown camera",
       [](nlohmann::json& j) {
         j["cameras"]["thermal"] = {{"device", 4}};
       },
       "unknown camera"},
      {"a camera without device", [](nlohmann::json& j) { j["cameras"]["foveal_left"].erase("device"); },
       "\"device\" is missing"},
      {"two cameras on one device", [](nlohmann::json& j) { j["cameras"]["foveal_left"]["device"] = "/dev/video0"; },
       "same device"},
      {"an unknown joint",
       [](nlohmann::json& j) {
         j["head"]["joints"]["jaw"] = {{"channel", 9}};
       },
       "unknown joint"},
      {"a channel out of range", [](nlohmann::json& j) { j["head"]["joints"]["neck_pitch"]["channel"] = 40; },
       "channel"},
      {"two joints on one channel", [](nlohmann::json& j) { j["head"]["joints"]["neck_yaw"]["channel"] = 0; },
       "also neck_pitch"},
      {"another controller", [](nlohmann::json& j) { j["head"]["controller"] = "dynamixel"; }, "pololu-maestro"},
      {"a typo in a key", [](nlohmann::json& j) { j["sync"]["tolerence_ms"] = 5; }, "unknown key \"tolerence_ms\""},
      {"a negative tolerance", [](nlohmann::json& j) { j["sync"]["tolerance_ms"] = -5; }, "tolerance_ms"},
      {"a string for a number", [](nlohmann::json& j) { j["cameras"]["foveal_left"]["fps"] = "thirty"; },
       "must be a number"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = GoodFile();
    c.spoil(j);
    const std::string path = Write("bad.json", j.dump());
    try {
      ReadDeviceFile(path);
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << c.what << ": " << m;
      EXPECT_NE(m.find(c.message), std::string::npos) << c.what << ": " << m;
    }
  }
  // A number too large for a double (found by tests/fuzz/fuzz_device_file: nlohmann's out_of_range
  // escaped without the file's name).
  const std::string huge = Write("huge.json", "{\"format\": \"saccade-devices\", \"version\": 55555e5545555555}");
  try {
    ReadDeviceFile(huge);
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(huge + ": ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("invalid JSON"), std::string::npos) << e.what();
  }
  // Not JSON, and no file at all.
  const std::string broken = Write("broken.json", "{\"format\": \"saccade-devices\",");
  EXPECT_THROW(ReadDeviceFile(broken), std::runtime_error);
  try {
    ReadDeviceFile(broken + ".missing");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open the device file"), std::string::npos) << e.what();
  }
}

TEST(DeviceFile, AResolutionThatIsNotTheCalibrationsIsRefused) {
  nlohmann::json j = GoodFile();
  j["cameras"]["foveal_left"].erase("calibration");
  j["cameras"]["peripheral_right"]["width"] = 1280;
  j["cameras"]["peripheral_right"]["height"] = 720;
  const std::string path = Write("resolution.json", j.dump());
  try {
    LoadDeviceHead(ReadDeviceFile(path));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("1280x720 but its calibration is for 640x480"), std::string::npos) << e.what();
  }
}

// Found by tests/fuzz/fuzz_device_file: a calibration the device file names but that does not
// exist was reported with the calibration's path only, not the device file that named it.
TEST(DeviceFile, AMissingCalibrationOrHeadIsReportedWithTheDeviceFile) {
  // The message of loading the device file at `path`; empty when it loaded.
  const auto load_error = [](const std::string& path) -> std::string {
    try {
      LoadDeviceHead(ReadDeviceFile(path));
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  nlohmann::json j = GoodFile();
  j["cameras"]["foveal_left"]["calibration"] = "calib/nowhere.yml";
  const std::string path = Write("missing_calibration.json", j.dump());
  std::string m = load_error(path);
  ASSERT_FALSE(m.empty()) << "a missing calibration was accepted";
  EXPECT_EQ(m.rfind(path + ": cameras.foveal_left calibration: ", 0), 0u) << m;
  EXPECT_NE(m.find("nowhere.yml"), std::string::npos) << m;
  j = GoodFile();
  j["head_description"] = "no_such_head";
  const std::string head = Write("missing_head.json", j.dump());
  m = load_error(head);
  ASSERT_FALSE(m.empty()) << "a missing head description was accepted";
  EXPECT_EQ(m.rfind(head + ": head_description: ", 0), 0u) << m;
  EXPECT_NE(m.find("no_such_head"), std::string::npos) << m;
}

TEST(DeviceFile, RealDevicesWithoutTheirControllerSayWhatIsMissing) {
  nlohmann::json j = GoodFile();
  j["cameras"]["foveal_left"].erase("calibration");
  const std::string path = Write("real.json", j.dump());
  auto state = std::make_shared<fake::MaestroState>();
  state->present = false;
  try {
    RealDevices devices(path, std::make_unique<fake::FakeBus>(state));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("serial 00012345 is not on the USB bus"), std::string::npos) << e.what();
  }
  // With the controller there, the cameras are next: none of these devices exist here.
  state->present = true;
  try {
    RealDevices devices(path, std::make_unique<fake::FakeBus>(state));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("camera peripheral_left: cannot open /dev/video0"), std::string::npos)
        << e.what();
  }
}

TEST(DeviceListing, ListsTheMaestrosAndTheCamerasAndSaysWhyOneCannotBeUsed) {
  auto state = std::make_shared<fake::MaestroState>();
  state->access_denied = true;
  fake::FakeBus bus(state);
  const std::string dir = ::testing::TempDir() + "/saccade_video4linux";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/video2");
  std::ofstream(dir + "/video2/name") << "HD Pro Webcam C920\n";
  const DeviceListing l = ListDevices(&bus, dir);
  ASSERT_EQ(l.controllers.size(), 1u) << "the webcam on the bus is not a controller";
  EXPECT_EQ(l.controllers[0].model, "Mini Maestro 12");
  EXPECT_NE(l.controllers[0].note.find("permission denied"), std::string::npos) << l.controllers[0].note;
  ASSERT_EQ(l.cameras.size(), 1u);
  EXPECT_EQ(l.cameras[0].device, "/dev/video2");
  EXPECT_EQ(l.cameras[0].name, "HD Pro Webcam C920");
  state->present = false;
  EXPECT_TRUE(ListDevices(&bus, dir + "/none").controllers.empty());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace saccade
