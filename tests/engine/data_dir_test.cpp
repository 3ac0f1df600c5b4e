// Where the program looks for the real data (engine/util/data_dir.h), on scratch directories.
#include "engine/util/data_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

namespace saccade {
namespace {
namespace fs = std::filesystem;

class DataDirRule : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("saccade_data_dir_" + std::to_string(std::random_device{}()));
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  std::string Made(const std::string& relative) {
    fs::create_directories(root_ / relative);
    return (root_ / relative).string();
  }
  std::string At(const std::string& relative) const { return (root_ / relative).string(); }
  fs::path root_;
};

TEST_F(DataDirRule, TheEnvironmentWinsEvenOverDirectoriesThatExist) {
  const std::string configured = Made("build/data");
  EXPECT_EQ(ChooseDataDir("/elsewhere/data", configured, At("xdg").c_str(), At("home").c_str(), Made("system")),
            "/elsewhere/data");
}

TEST_F(DataDirRule, TheConfiguredDirectoryWhenItExists) {
  const std::string configured = Made("build/data");
  Made("xdg/saccade/data");
  EXPECT_EQ(ChooseDataDir(nullptr, configured, At("xdg").c_str(), At("home").c_str(), Made("system")), configured);
  EXPECT_EQ(ChooseDataDir("", configured, nullptr, nullptr, At("system")), configured);
}

TEST_F(DataDirRule, AnInstalledProgramWhoseBuildDirectoryIsMissingLooksInTheUsersDataHome) {
  // No data anywhere yet: the user's directory is where it should go (and what messages name).
  EXPECT_EQ(ChooseDataDir(nullptr, At("build/data"), At("xdg").c_str(), At("home").c_str(), At("system")),
            At("xdg/saccade/data"));
  EXPECT_EQ(ChooseDataDir(nullptr, At("build/data"), nullptr, At("home").c_str(), At("system")),
            At("home/.local/share/saccade/data"));
  EXPECT_EQ(ChooseDataDir(nullptr, At("build/data"), "", At("home").c_str(), At("system")),
            At("home/.local/share/saccade/data"));
}

TEST_F(DataDirRule, TheSystemDirectoryWhenTheUserHasNone) {
  const std::string system = Made("system");
  EXPECT_EQ(ChooseDataDir(nullptr, At("build/data"), At("xdg").c_str(), At("home").c_str(), system), system);
  // The user's own copy comes first.
  const std::string user = Made("home/.local/share/saccade/data");
  EXPECT_EQ(ChooseDataDir(nullptr, At("build/data"), nullptr, At("home").c_str(), system), user);
}

TEST_F(DataDirRule, WithNoHomeAndNoSystemDirectoryTheConfiguredOneIsNamed) {
  EXPECT_EQ(ChooseDataDir(nullptr, At("build/data"), nullptr, nullptr, At("system")), At("build/data"));
}

}  // namespace
}  // namespace saccade
