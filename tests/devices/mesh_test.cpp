#include "devices/sim/mesh.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "devices/sim/builtin_objects.h"
#include "tests/support/scratch_dir.h"
#include "tests/support/test_data.h"

namespace saccade::sim {
namespace {
namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir = test::ProcessScratchDir("saccade_mesh_") / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// A unit square as a quad with CRLF line ends, a negative index and the YCB trailing space.
fs::path WriteSquare(const std::string& name, bool with_texture = true, const std::string& extra = "") {
  const fs::path dir = TempDir(name);
  std::ofstream(dir / "textured.obj", std::ios::binary)
      << "# test\r\nmtllib textured.mtl\r\nv 0 0 0\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0.5\r\n"
         "vt 0 0\r\nvt 1 0\r\nvt 1 1\r\nvt 0 1\r\nf 1/1 2/2 3/3 -1/-1\r\n"
      << extra;
  std::ofstream(dir / "textured.mtl", std::ios::binary) << "newmtl m\r\nmap_Kd tex.png \r\n";
  if (with_texture) cv::imwrite((dir / "tex.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(10, 20, 30)));
  return dir;
}

TEST(ObjLoader, ReadsQuadsCrlfNegativeIndicesAndTrailingSpaceInMtl) {
  const TexturedMesh mesh = LoadObjectFolder(WriteSquare("square").string());
  EXPECT_EQ(mesh.positions.size(), 4u);
  EXPECT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.texture.cols, 8);
  EXPECT_FLOAT_EQ(mesh.positions[3].z(), 0.5f);
  EXPECT_FLOAT_EQ(mesh.uvs[2].x(), 1.f);
  EXPECT_NEAR(mesh.normals[0].norm(), 1.0, 1e-6);  // computed: the file has none
}

TEST(ObjLoader, RecomputesNormalsGivenAsNan) {
  const fs::path dir = TempDir("nan_normal");
  std::ofstream(dir / "textured.obj") << "mtllib textured.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n"
                                         "vn nan nan nan\nvn 0 0 1\nf 1/1/1 2/1/2 3/1/2\n";
  std::ofstream(dir / "textured.mtl") << "newmtl m\nmap_Kd tex.png\n";
  cv::imwrite((dir / "tex.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  const TexturedMesh mesh = LoadObjectFolder(dir.string());
  ASSERT_EQ(mesh.normals.size(), 3u);
  for (const auto& n : mesh.normals) {
    EXPECT_TRUE(n.allFinite());
    EXPECT_NEAR(n.z(), 1.0f, 1e-6f);
  }
}

TEST(ObjLoader, MissingTextureIsAnErrorNamingIt) {
  try {
    LoadObjectFolder(WriteSquare("no_texture", false).string());
    FAIL();
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("tex.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

// A texture name that is a directory ("." here; tests/fuzz/fuzz_obj found "map_Kd tex.png //"):
// the message names the material library that names it, not the name alone. Absolute names are
// refused before (ReferencedFilesAreRelativeNamesWithoutControlCharacters).
TEST(ObjLoader, ATextureThatIsNotAnImageFileNamesTheMaterialLibrary) {
  const fs::path dir = WriteSquare("texture_is_a_directory");
  const std::string mtl = (dir / "textured.mtl").string();
  // The message of loading the folder with `map_kd` as its material's texture; empty when it loaded.
  const auto load_error = [&](const std::string& map_kd) -> std::string {
    std::ofstream(mtl, std::ios::binary) << "newmtl m\nmap_Kd " << map_kd << "\n";
    try {
      LoadObjectFolder(dir.string());
    } catch (const MeshError& e) {
      return e.what();
    }
    return "";
  };
  std::string m = load_error("tex.png .");
  ASSERT_FALSE(m.empty()) << "a directory was accepted as a texture";
  EXPECT_EQ(m.rfind(mtl + ": texture '", 0), 0u) << m;
  EXPECT_NE(m.find("is not a file"), std::string::npos) << m;
  m = load_error("textured.obj");
  ASSERT_FALSE(m.empty()) << "an OBJ was accepted as a texture";
  EXPECT_EQ(m.rfind(mtl + ": texture '", 0), 0u) << m;
  EXPECT_NE(m.find("cannot be decoded as an image"), std::string::npos) << m;
}

// Names with control characters or absolute paths are refused with the file and line that hold
// them (tests/fuzz/fuzz_obj found "mtllib /\0\0\0\x80/ed.mtl": the NUL ends the name for the
// file system, which then sees "/", and a message cut at the NUL names only "/").
TEST(ObjLoader, ReferencedFilesAreRelativeNamesWithoutControlCharacters) {
  const fs::path dir = WriteSquare("referenced_names");
  const std::string obj = (dir / "textured.obj").string(), mtl = (dir / "textured.mtl").string();
  const std::string body = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n";
  // The message of loading the folder with these files; empty when it loaded.
  const auto load_error = [&](const std::string& obj_text, const std::string& mtl_text) -> std::string {
    std::ofstream(obj, std::ios::binary) << obj_text;
    std::ofstream(mtl, std::ios::binary) << mtl_text;
    try {
      LoadObjectFolder(dir.string());
    } catch (const MeshError& e) {
      return e.what();
    }
    return "";
  };
  const std::string good_mtl = "newmtl m\nmap_Kd tex.png\n";
  ASSERT_EQ(load_error("mtllib textured.mtl\n" + body, good_mtl), "");
  static const char kNulName[] = "mtllib /\0\0\0\x80/ed.mtl\n";
  const std::string nul_name(kNulName, sizeof kNulName - 1);
  std::string m = load_error(nul_name + body, good_mtl);
  EXPECT_EQ(m.rfind(obj + ":1: material library (mtllib) name has a control character", 0), 0u) << m;
  EXPECT_EQ(m.find('\0'), std::string::npos);
  m = load_error("mtllib /etc/textured.mtl\n" + body, good_mtl);
  EXPECT_EQ(m.rfind(obj + ":1: material library (mtllib) '/etc/textured.mtl' is not a path relative", 0), 0u) << m;
  m = load_error("mtllib \n" + body, good_mtl);
  EXPECT_EQ(m.rfind(obj + ":1: material library (mtllib) without a file name", 0), 0u) << m;
  m = load_error("mtllib textured.mtl\n" + body, "newmtl m\n\nmap_Kd -s 1 1 1 /tmp/tex.png\n");
  EXPECT_EQ(m.rfind(mtl + ":3: diffuse texture (map_Kd) '/tmp/tex.png' is not a path relative", 0), 0u) << m;
  m = load_error("mtllib textured.mtl\n" + body, "newmtl m\nmap_Kd te\x01x.png\n");
  EXPECT_EQ(m.rfind(mtl + ":2: diffuse texture (map_Kd) name has a control character", 0), 0u) << m;
}

TEST(ObjLoader, BadFaceIndexNamesTheLine) {
  try {
    LoadObjectFolder(WriteSquare("bad_index", true, "f 1/1 2/2 9/9\r\n").string());
    FAIL();
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("textured.obj:12"), std::string::npos) << e.what();
  }
  try {
    LoadObjectFolder(WriteSquare("bad_vertex", true, "v 1 nan-ish 2\r\n").string());
    FAIL();
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("bad vertex"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadObjectFolder("/nonexistent/folder"), MeshError);
}

TEST(ObjLoader, LoadsAYcbScanWithItsTexture) {
  SACCADE_REQUIRE_DATA(folder, "ycb/003_cracker_box");
  MeshLoadOptions options;
  options.texels_per_metre = 2700;
  const TexturedMesh mesh = LoadObjectFolder(folder, options);
  EXPECT_EQ(mesh.triangles.size(), 16384u);
  EXPECT_GT(mesh.positions.size(), 8000u);
  // Texture decoded at reduced size (what the foveal camera resolves), not 4096x4096.
  EXPECT_LT(mesh.texture.cols, 4096);
  EXPECT_GE(mesh.texture.cols, 512);
  // The texture is not the black fallback of a dropped material.
  EXPECT_GT(cv::mean(mesh.texture)[2], 20.0);
  const auto box = mesh.Bounds();
  EXPECT_NEAR(box.sizes().x(), 0.072, 0.003);
  EXPECT_NEAR(box.sizes().y(), 0.164, 0.003);
  EXPECT_NEAR(box.sizes().z(), 0.213, 0.003);
}

TEST(ObjWriter, AWrittenObjectFolderLoadsBackAsTheSameMesh) {
  const TexturedMesh original = MakeBuiltinObject("soup_can");
  const fs::path dir = TempDir("written") / "soup_can";
  WriteObjectFolder(original, dir.string());
  const TexturedMesh loaded = LoadObjectFolder(dir.string());
  ASSERT_EQ(loaded.triangles.size(), original.triangles.size());
  ASSERT_EQ(loaded.positions.size(), original.positions.size());
  float position_error = 0, uv_error = 0;
  for (size_t t = 0; t < original.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = original.triangles[t][k], b = loaded.triangles[t][k];
      position_error = std::max(position_error, (original.positions[a] - loaded.positions[b]).norm());
      uv_error = std::max(uv_error, (original.uvs[a] - loaded.uvs[b]).norm());
    }
  EXPECT_LT(position_error, 1e-6f);
  EXPECT_LT(uv_error, 1e-6f);
  ASSERT_EQ(loaded.texture.size(), original.texture.size());
  EXPECT_EQ(cv::norm(loaded.texture, original.texture, cv::NORM_INF), 0.0) << "PNG keeps the texture exactly";
  EXPECT_THROW(WriteObjectFolder(original, "/proc/no_such_folder/x"), MeshError);
}

TEST(BuiltinObjects, AtLeastTenTexturedBoxesCansAndBottles) {
  const auto& names = BuiltinObjectNames();
  ASSERT_GE(names.size(), 10u);
  int boxes = 0, cans = 0, bottles = 0;
  for (const auto& name : names) {
    boxes += name.find("box") != std::string::npos || name.find("pack") != std::string::npos ||
             name.find("carton") != std::string::npos;
    cans += name.find("can") != std::string::npos;
    bottles += name.find("bottle") != std::string::npos;
    TexturedMesh mesh = MakeBuiltinObject(name);
    EXPECT_NO_THROW(mesh.Validate()) << name;
    const auto box = mesh.Bounds();
    EXPECT_GT(box.sizes().minCoeff(), 0.02f) << name;
    EXPECT_LT(box.sizes().maxCoeff(), 0.35f) << name;
    EXPECT_NEAR(box.min().z(), 0.0f, 1e-6) << name;  // stands on its base
    // Textured: the label has structure, not one flat colour.
    cv::Mat grey;
    cv::cvtColor(mesh.texture, grey, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev);
    EXPECT_GT(stddev[0], 20.0) << name;
  }
  EXPECT_GE(boxes, 3);
  EXPECT_GE(cans, 3);
  EXPECT_GE(bottles, 3);
}

TEST(BuiltinObjects, AreDeterministic) {
  const TexturedMesh a = MakeBuiltinObject("soup_can"), b = MakeBuiltinObject("soup_can");
  ASSERT_EQ(a.positions.size(), b.positions.size());
  EXPECT_EQ(cv::norm(a.texture, b.texture, cv::NORM_INF), 0.0);
  EXPECT_THROW(MakeBuiltinObject("no_such_thing"), MeshError);
}

}  // namespace
}  // namespace saccade::sim
