#include "devices/sim/scene.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/util/data_dir.h"
#include "tests/support/scratch_dir.h"
#include "tests/support/test_data.h"

namespace saccade::sim {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

HeadModel Model() { return HeadModel::FromUrdfFile(DefaultHeadDirectory() + "/head.urdf"); }
std::string SceneAsset(const std::string& name) { return AssetsDir() + "/scenes/" + name; }

fs::path TempDir() {
  const fs::path dir = test::ProcessScratchDir("saccade_scene_");
  return dir;
}

json DefaultJson() {
  std::ifstream in(SceneAsset("default.json"));
  return json::parse(in);
}

TEST(Scene, DefaultSceneOfBuiltinObjectsLoads) {
  const LoadedScene s = LoadSceneFile(SceneAsset("default.json"), Model());
  EXPECT_EQ(s.scene.objects.size(), 5u);
  EXPECT_EQ(s.GeometryProblem(), "");
  for (const auto& mesh : s.meshes) EXPECT_EQ(mesh->source.rfind("builtin:", 0), 0u);
  // About 1 m in front of the head.
  for (const auto& o : s.scene.objects) {
    const double d =
        (Eigen::Vector3d(o.x, o.y, 0.05) - (s.scene.head_position + Eigen::Vector3d(0.08, 0, 0.23))).norm();
    EXPECT_GT(d, 0.8) << o.name;
    EXPECT_LT(d, 1.25) << o.name;
  }
}

TEST(Scene, YcbSceneLoadsFromTheDataDirectory) {
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const LoadedScene s = LoadSceneFile(SceneAsset("ycb_five.json"), Model());
  EXPECT_EQ(s.scene.objects.size(), 5u);
  for (const auto& mesh : s.meshes) EXPECT_EQ(mesh->triangles.size(), 16384u);
}

TEST(Scene, WritesWhatItReads) {
  const Scene a = ReadSceneFile(SceneAsset("default.json"), Model());
  const fs::path path = TempDir() / "roundtrip.json";
  WriteSceneFile(path.string(), a);
  const Scene b = ReadSceneFile(path.string(), Model());
  EXPECT_EQ(SceneToJson(a), SceneToJson(b));
}

struct Malformed {
  std::string name;
  std::function<void(json&)> edit;  // applied to the default scene; or raw text below
  std::string raw;
  std::vector<std::string> expected;  // substrings of the message besides the file name
};

class MalformedScene : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedScene, FailsWithAMessageNamingFileFieldAndProblem) {
  const Malformed& m = GetParam();
  const fs::path path = TempDir() / (m.name + ".json");
  if (!m.raw.empty()) {
    std::ofstream(path) << m.raw;
  } else {
    json j = DefaultJson();
    m.edit(j);
    std::ofstream(path) << j.dump(2);
  }
  try {
    LoadSceneFile(path.string(), Model());
    FAIL() << m.name << " was accepted";
  } catch (const SceneError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    for (const auto& s : m.expected)
      EXPECT_NE(message.find(s), std::string::npos) << "'" << s << "' not in: " << message;
  }
}

fs::path MeshWithoutTexture() {
  const fs::path dir = TempDir() / "untextured_mesh";
  fs::create_directories(dir);
  std::ofstream(dir / "textured.obj")
      << "mtllib textured.mtl\nv 0 0 0\nv 0.1 0 0\nv 0 0.1 0.1\nvt 0 0\nf 1/1 2/1 3/1\n";
  std::ofstream(dir / "textured.mtl") << "newmtl m\nmap_Kd texture_map.jpg \n";
  return dir;
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, MalformedScene,
    ::testing::Values(
        Malformed{"invalid_json", nullptr, "{\"objects\": [ {\"name\": \"a\",, } ]", {"invalid JSON"}},
        Malformed{"missing_field",
                  [](json& j) { j["objects"][1].erase("position"); },
                  "",
                  {"objects[1].position", "missing"}},
        Malformed{"wrong_type",
                  [](json& j) { j["objects"][0]["position"] = "near"; },
                  "",
                  {"objects[0].position", "array of 2 numbers"}},
        Malformed{"wrong_type_number", [](json& j) { j["ambient"] = "bright"; }, "", {"ambient", "must be a number"}},
        Malformed{"unknown_mesh_folder",
                  [](json& j) { j["objects"][2]["mesh"] = "/nonexistent/ycb/999_thing"; },
                  "",
                  {"objects[2].mesh", "does not exist"}},
        Malformed{"mesh_texture_missing",
                  [](json& j) { j["objects"][2]["mesh"] = MeshWithoutTexture().string(); },
                  "",
                  {"objects[2].mesh", "texture_map.jpg", "does not exist"}},
        Malformed{"overlapping_objects",
                  [](json& j) { j["objects"][1]["position"] = j["objects"][0]["position"]; },
                  "",
                  {"objects[1].position", "overlaps"}},
        Malformed{"off_the_table",
                  [](json& j) {
                    j["objects"][3]["position"] = {0.85, 0.69};
                  },
                  "",
                  {"objects[3].position", "table"}},
        Malformed{"joint_outside_limits",
                  [](json& j) { j["head"]["joints"][2] = 1.2; },
                  "",
                  {"head.joints", "neck_yaw", "outside"}},
        Malformed{"wrong_joint_count",
                  [](json& j) {
                    j["head"]["joints"] = {0.1, 0.2};
                  },
                  "",
                  {"head.joints", "7 numbers"}},
        Malformed{"unknown_field",
                  [](json& j) {
                    j["objects"][0]["postion"] = {0.9, 0.1};
                  },
                  "",
                  {"objects[0].postion", "unknown field"}},
        Malformed{"duplicate_name",
                  [](json& j) { j["objects"][4]["name"] = j["objects"][0]["name"]; },
                  "",
                  {"objects[4].name", "used by another"}},
        Malformed{"unknown_builtin",
                  [](json& j) { j["objects"][0]["mesh"] = "builtin:spaceship"; },
                  "",
                  {"objects[0].mesh", "spaceship"}},
        Malformed{"no_objects", [](json& j) { j.erase("objects"); }, "", {"objects", "missing"}},
        Malformed{"backdrop_on_table", [](json& j) { j["backdrop"]["distance"] = 1.0; }, "", {"backdrop.distance"}}),
    [](const ::testing::TestParamInfo<Malformed>& param_info) { return param_info.param.name; });

TEST(Scene, UnreadableFileIsNamed) {
  try {
    ReadSceneFile("/nonexistent/scene.json", Model());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.json"), std::string::npos);
  }
}

// Found by tests/fuzz/fuzz_scene: a number too large for a double is nlohmann's out_of_range, not a
// parse_error, and escaped without the file's name.
TEST(Scene, ANumberTooLargeIsRefusedWithTheFile) {
  try {
    ParseScene(R"({"seed": 7777E7777777777, "objects": []})", "huge.json", Model());
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("huge.json: invalid JSON", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace saccade::sim

namespace saccade::sim {
namespace {

TEST(Footprint, OverlapCountsContainmentAndIgnoresRepeatedVertices) {
  const Polygon big = {{0, 0}, {1, 0}, {1, 1}, {1, 1 + 1e-13}, {0, 1}};
  const Polygon small = {{0.4, 0.4}, {0.6, 0.4}, {0.6, 0.6}, {0.4, 0.6}};
  const Polygon apart = {{2, 0}, {3, 0}, {3, 1}};
  EXPECT_TRUE(ConvexOverlap(big, small));
  EXPECT_TRUE(ConvexOverlap(small, big));
  EXPECT_FALSE(ConvexOverlap(big, apart));
  EXPECT_NEAR(ConvexDistance(big, apart), 1.0, 1e-12);
  EXPECT_EQ(ConvexDistance(big, small), 0.0);
  const Polygon hull = ConvexHull({{0, 0}, {1, 0}, {0.5, 0.5}, {1, 1}, {0, 1}, {0.2, 0.8}});
  EXPECT_EQ(hull.size(), 4u);
}

}  // namespace
}  // namespace saccade::sim
