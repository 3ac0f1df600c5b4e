// Rendering tests: need an X display (the test command runs them under Xvfb).
#include "devices/sim/renderer.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "devices/sim/sim_devices.h"
#include "engine/util/data_dir.h"
#include "tests/support/aim.h"
#include "tests/support/scratch_dir.h"
#include "tests/support/test_data.h"

namespace saccade::sim {
namespace {

Head TheHead() { return LoadHead(DefaultHeadDirectory()); }
std::string SceneAsset(const std::string& name) { return AssetsDir() + "/scenes/" + name; }

#define REQUIRE_DISPLAY() \
  ASSERT_TRUE(HaveDisplay()) << "rendering tests need an X display: run them under xvfb-run (scripts/test.sh does)"

/// Bounding box of the pixels with this id (empty rect if none).
cv::Rect IdBounds(const cv::Mat& ids, uint16_t id) {
  cv::Mat mask = ids == id;
  return cv::boundingRect(mask);
}

struct VertexCheck {
  int checked = 0;    // vertices projected inside the image and not hidden by another object
  int on_object = 0;  // of those, with the object's id within 1 px
  int depth_ok = 0;   // of those, rendered depth at most the vertex's depth (+2 mm)
  int occluded = 0;
};

VertexCheck CheckVertices(const LoadedScene& scene, const Head& head, const RenderedFrames& frames, CameraId camera) {
  VertexCheck c;
  const PinholeCamera cam = head.Camera(camera);
  const auto& r = frames.cameras[static_cast<size_t>(Index(camera))];
  const Isometry3d cam_from_world = frames.world_from_camera[static_cast<size_t>(Index(camera))].inverse();
  for (size_t o = 0; o < scene.scene.objects.size(); ++o) {
    const Isometry3d cam_from_object = cam_from_world * scene.WorldFromObject(o);
    const uint16_t id = ObjectId(o);
    for (const auto& v : scene.meshes[o]->positions) {
      const Eigen::Vector3d p = cam_from_object * v.cast<double>();
      const auto pixel = cam.Project(p);
      if (!pixel || !cam.InImage(*pixel, 1.5)) continue;
      const int x = static_cast<int>(std::lround(pixel->x())), y = static_cast<int>(std::lround(pixel->y()));
      bool found = false, hidden = false;
      float nearest = 1e9f;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const uint16_t seen = r.ids.at<uint16_t>(y + dy, x + dx);
          const float d = r.depth.at<float>(y + dy, x + dx);
          if (seen == id) found = true;
          if (seen != id && seen > kIdBackground && d < p.z() - 0.002) hidden = true;
          if (d > 0) nearest = std::min(nearest, d);
        }
      }
      if (hidden && !found) {
        ++c.occluded;
        continue;
      }
      ++c.checked;
      c.on_object += found;
      c.depth_ok += nearest <= p.z() + 0.002;
    }
  }
  return c;
}

TEST(SceneRenderer, MeshVerticesLandOnTheirObjectInTheIdMapOfAllFourCameras) {
  REQUIRE_DISPLAY();
  SACCADE_REQUIRE_DATA(ycb, "ycb");
  const Head head = TheHead();
  const LoadedScene scene = LoadSceneFile(SceneAsset("ycb_five.json"), head.model);
  SceneRenderer renderer(scene, head);
  Head placed = head;
  placed.world_from_base = scene.scene.WorldFromHeadBase();
  JointState turned = scene.scene.joints;
  turned[Index(JointId::kNeckYaw)] = 0.15;
  turned[Index(JointId::kNeckRoll)] = -0.08;
  turned[Index(JointId::kHeadTilt)] = 0.3;
  const JointState at_mustard = test::AimFovealAt(placed, scene.scene.joints, {1.02, -0.24, 0.1});
  for (const JointState& q : {scene.scene.joints, turned, at_mustard}) {
    const RenderedFrames frames = renderer.Render(q, true);
    for (CameraId camera : kAllCameras) {
      const VertexCheck c = CheckVertices(scene, placed, frames, camera);
      EXPECT_GT(c.checked, 1000) << CameraName(camera);
      EXPECT_EQ(c.on_object, c.checked) << CameraName(camera) << ": " << c.checked - c.on_object
                                        << " vertices project more than 1 px off their object";
      // Depth: at a vertex's pixel the nearest surface is the vertex's own (or an occluder), never
      // behind it; a few vertices at grazing silhouettes see 1 px of deeper surface.
      EXPECT_GE(c.depth_ok, 0.999 * c.checked) << CameraName(camera) << ": rendered depth behind vertices";
    }
  }
}

TEST(SceneRenderer, CrackerBoxAtOneMetreIsAboutThreeTimesLargerInTheFovealImage) {
  REQUIRE_DISPLAY();
  SACCADE_REQUIRE_DATA(ycb, "ycb/003_cracker_box");
  const Head head = TheHead();
  Scene s = ReadSceneFile(SceneAsset("ycb_five.json"), head.model);
  s.objects = {SceneObject{"cracker_box", "data:ycb/003_cracker_box", 0.92, 0.0, 0.0}};
  const LoadedScene scene = LoadScene(s);
  Head placed = head;
  placed.world_from_base = scene.scene.WorldFromHeadBase();
  const Eigen::Vector3d centre(0.92, 0.0, 0.106);
  const JointState q = test::AimFovealAt(placed, scene.scene.joints, centre);
  const double distance = (placed.WorldFromCamera(CameraId::kFovealLeft, q).translation() - centre).norm();
  EXPECT_NEAR(distance, 1.0, 0.1);
  SceneRenderer renderer(scene, head);
  const RenderedFrames frames = renderer.Render(q, true);
  for (auto [peripheral, foveal] : {std::pair{CameraId::kPeripheralLeft, CameraId::kFovealLeft},
                                    std::pair{CameraId::kPeripheralRight, CameraId::kFovealRight}}) {
    const cv::Rect p = IdBounds(frames.cameras[static_cast<size_t>(Index(peripheral))].ids, ObjectId(0));
    const cv::Rect f = IdBounds(frames.cameras[static_cast<size_t>(Index(foveal))].ids, ObjectId(0));
    ASSERT_GT(p.area(), 0);
    // The whole box is in the foveal image, clear of its borders.
    EXPECT_GT(f.x, 0);
    EXPECT_GT(f.y, 0);
    EXPECT_LT(f.br().x, 640);
    EXPECT_LT(f.br().y, 480);
    const double height_ratio = static_cast<double>(f.height) / p.height;
    const double width_ratio = static_cast<double>(f.width) / p.width;
    EXPECT_GE(height_ratio, 2.5) << CameraName(foveal);
    EXPECT_LE(height_ratio, 3.5) << CameraName(foveal);
    EXPECT_GE(width_ratio, 2.5) << CameraName(foveal);
    EXPECT_LE(width_ratio, 3.5) << CameraName(foveal);
    std::printf("[ measured ] %s: box %dx%d px, %s: %dx%d px, ratio %.2f (height) %.2f (width)\n",
                CameraName(peripheral).c_str(), p.width, p.height, CameraName(foveal).c_str(), f.width, f.height,
                height_ratio, width_ratio);
  }
}

TEST(SceneRenderer, RenderingIsDeterministic) {
  REQUIRE_DISPLAY();
  const Head head = TheHead();
  const LoadedScene scene = LoadSceneFile(SceneAsset("default.json"), head.model);
  SceneRenderer first(scene, head);
  const RenderedFrames a = first.Render(scene.scene.joints, true);
  const RenderedFrames b = first.Render(scene.scene.joints, true);
  SceneRenderer second(scene, head);
  const RenderedFrames c = second.Render(scene.scene.joints, true);
  for (size_t i = 0; i < kNumCameras; ++i) {
    EXPECT_EQ(cv::norm(a.cameras[i].color, b.cameras[i].color, cv::NORM_INF), 0.0) << i;
    EXPECT_EQ(cv::norm(a.cameras[i].color, c.cameras[i].color, cv::NORM_INF), 0.0) << i;
    EXPECT_EQ(cv::norm(a.cameras[i].ids, c.cameras[i].ids, cv::NORM_INF), 0.0) << i;
    EXPECT_EQ(cv::norm(a.cameras[i].depth, c.cameras[i].depth, cv::NORM_INF), 0.0) << i;
    // Something was rendered: all five objects and the background in the peripheral views.
    if (i < 2) {
      for (size_t o = 0; o < scene.scene.objects.size(); ++o)
        EXPECT_GT(cv::countNonZero(a.cameras[i].ids == ObjectId(o)), 50) << o;
    }
  }
  // A different joint state gives a different image.
  JointState q = scene.scene.joints;
  q[Index(JointId::kNeckYaw)] += 0.05;
  EXPECT_GT(cv::norm(first.Render(q, false).cameras[0].color, a.cameras[0].color, cv::NORM_L1), 0.0);
}

TEST(SceneRenderer, ATeacherMoveShowsInTheNextFrame) {
  REQUIRE_DISPLAY();
  const Head head = TheHead();
  LoadedScene scene = LoadSceneFile(SceneAsset("default.json"), head.model);
  SceneRenderer renderer(scene, head);
  const RenderedFrames before = renderer.Render(scene.scene.joints, true);
  const int soup = scene.scene.FindObject("soup");
  scene.scene.objects[static_cast<size_t>(soup)].y += 0.05;
  renderer.UpdateObjectPoses(scene);
  const RenderedFrames after = renderer.Render(scene.scene.joints, true);
  const cv::Rect a = IdBounds(before.cameras[0].ids, ObjectId(static_cast<size_t>(soup)));
  const cv::Rect b = IdBounds(after.cameras[0].ids, ObjectId(static_cast<size_t>(soup)));
  // 5 cm to the left (+y) at about 1 m is about 25 px to the left in the peripheral image.
  EXPECT_NEAR(a.x - b.x, 533 * 0.05 / 0.95, 6);
}

TEST(SceneRenderer, TheIdPassAloneGivesTheSameIdsAsAWholeFrame) {
  REQUIRE_DISPLAY();
  const Head head = TheHead();
  // The built-in objects: the id pass is the renderer's, whatever the meshes (no data needed).
  const LoadedScene scene = LoadSceneFile(SceneAsset("default.json"), head.model);
  SceneRenderer renderer(scene, head);
  const RenderedFrames frames = renderer.Render(scene.scene.joints, true);
  for (CameraId camera : kAllCameras) {
    const cv::Mat ids = renderer.RenderIds(scene.scene.joints, camera);
    const cv::Mat& full = frames.cameras[static_cast<size_t>(Index(camera))].ids;
    ASSERT_EQ(ids.size(), full.size());
    cv::Mat objects_only = full.clone();
    objects_only.setTo(0, full <= kIdBackground);
    EXPECT_EQ(cv::countNonZero(ids != objects_only), 0) << "camera " << Index(camera);
    EXPECT_GT(cv::countNonZero(ids), 1000) << "camera " << Index(camera) << " sees objects";
  }
  // The colour frame after it is the scene's as before.
  const RenderedFrames again = renderer.Render(scene.scene.joints, false);
  EXPECT_EQ(cv::norm(again.cameras[0].color, frames.cameras[0].color, cv::NORM_INF), 0);
}

TEST(SceneRenderer, WithoutADisplayItFailsWithAMessage) {
  const char* display = std::getenv("DISPLAY");
  const std::string saved = display ? display : "";
  unsetenv("DISPLAY");
  const Head head = TheHead();
  const LoadedScene scene = LoadSceneFile(SceneAsset("default.json"), head.model);
  try {
    SceneRenderer renderer(scene, head);
    ADD_FAILURE() << "no error without a display";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("DISPLAY"), std::string::npos) << e.what();
  }
  if (!saved.empty()) setenv("DISPLAY", saved.c_str(), 1);
}

// The arrangement the simulated teacher's move left, saved as a scene file (the window's "Save
// scene"): it opens again with the moved object where the move put it, the others where they were.
TEST(SimDeviceSet, SavesTheArrangementTheTeacherLeftAsASceneThatOpensAgain) {
  REQUIRE_DISPLAY();
  const Head head = TheHead();
  const std::string scene_file = SceneAsset("default.json");
  const Scene before = ReadSceneFile(scene_file, head.model);
  SimDeviceSet devices(scene_file, DefaultHeadDirectory(), 5);
  TeacherRequest request;
  request.push = 1;
  request.target = Eigen::Vector3d(before.objects[1].x, before.objects[1].y, 0.05);
  const TeacherReply moved = devices.automatic_teacher()->Move(request);
  ASSERT_TRUE(moved.ok) << moved.error;
  const std::string saved = (test::ProcessScratchDir("saccade_save_scene_") / "arranged" / "scene.json").string();
  devices.SaveScene(saved);
  const LoadedScene after = LoadSceneFile(saved, head.model);
  EXPECT_EQ(after.GeometryProblem(), "");
  ASSERT_EQ(after.scene.objects.size(), before.objects.size());
  int moved_objects = 0;
  for (size_t i = 0; i < before.objects.size(); ++i) {
    const SceneObject &a = before.objects[i], &b = after.scene.objects[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.mesh, b.mesh);  // builtin: references stay as they are
    const double shift = std::hypot(b.x - a.x, b.y - a.y);
    if (shift > 1e-9 || std::abs(b.yaw - a.yaw) > 1e-9) {
      ++moved_objects;
      EXPECT_GE(shift, 0.03) << a.name << ": the teacher's moves are 3-10 cm";
      EXPECT_LE(shift, 0.10 + 1e-9) << a.name;
    }
  }
  EXPECT_EQ(moved_objects, 1) << moved.note;
  EXPECT_THROW(devices.SaveScene("/proc/no_such_folder/scene.json"), SceneError);
}

/// The left peripheral image a renderer of its own makes of `scene` at the head's posture `q`:
/// the renderer is deterministic, so the device's next frame must be this one exactly.
cv::Mat RenderedAlone(const LoadedScene& scene, const Head& head, const JointState& q) {
  SceneRenderer alone(scene, head);
  return alone.Render(q, false).cameras[Index(CameraId::kPeripheralLeft)].color;
}

bool SameImage(const cv::Mat& a, const cv::Mat& b) { return a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0; }

cv::Mat GrabLeft(FrameSource& cameras) {
  const FrameResult r = cameras.Grab();
  EXPECT_TRUE(r.ok) << r.error;
  return r.frames.images[Index(CameraId::kPeripheralLeft)];
}

// A person's hand on the simulated table (the window's Table tab): what it slides, puts on the
// table or takes away is what the cameras see at their next frame, an object stops at another
// one, and letting go says what the simulated teacher would not have done.
TEST(SimDeviceSet, WhatAHandArrangesIsWhatTheCamerasSeeNext) {
  REQUIRE_DISPLAY();
  const Head head = TheHead();
  SimDeviceSet devices(SceneAsset("default.json"), DefaultHeadDirectory(), 5);
  Arrangement& table = *devices.arrangement();
  Head placed = head;
  placed.world_from_base = devices.scene().scene.WorldFromHeadBase();
  const JointState q = devices.actuator().State();
  const cv::Mat before = GrabLeft(devices.cameras());

  const TableLayout layout = table.Layout();
  ASSERT_EQ(layout.objects.size(), 5u);
  EXPECT_NE(std::find(layout.addable.begin(), layout.addable.end(), "builtin:cereal_box"), layout.addable.end());
  const int soup = layout.Find("soup");
  ASSERT_GE(soup, 0);
  const TableObject s0 = layout.objects[static_cast<size_t>(soup)];

  // 6 cm to the side and 10 degrees: there, and seen there.
  HandMove m = table.Slide("soup", s0.x, s0.y - 0.06, s0.yaw + 10 * M_PI / 180);
  EXPECT_EQ(m.stopped_by, "");
  EXPECT_NEAR(m.y, s0.y - 0.06, 1e-12);
  m = table.LetGo("soup");
  EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
  ASSERT_FALSE(m.left_view.empty());
  const cv::Mat after_slide = GrabLeft(devices.cameras());
  EXPECT_FALSE(SameImage(after_slide, before));
  EXPECT_TRUE(SameImage(after_slide, RenderedAlone(devices.scene(), placed, q)));
  EXPECT_TRUE(SameImage(m.left_view, after_slide)) << "the view after letting go is the next frame";

  // Into the cereal box: it stops at it.
  const TableObject cereal = table.Layout().objects[static_cast<size_t>(table.Layout().Find("cereal"))];
  m = table.Slide("soup", cereal.x, cereal.y, 0);
  EXPECT_EQ(m.stopped_by, "cereal");
  EXPECT_EQ(devices.scene().GeometryProblem(), "");
  // To the table's near corner on the right, away from every camera's view and far: said.
  table.Slide("soup", s0.x, s0.y, s0.yaw);
  GrabLeft(devices.cameras());                                  // the cameras see it where it started
  ASSERT_EQ(table.Slide("soup", 0.5, s0.y, 0).stopped_by, "");  // round the tea box
  m = table.Slide("soup", 0.45, -0.68, 0);
  ASSERT_EQ(m.stopped_by, "the table's edge");
  m = table.LetGo("soup");
  const bool unseen = std::any_of(m.warnings.begin(), m.warnings.end(), [](const std::string& w) {
    return w.find("no camera sees it") != std::string::npos;
  });
  EXPECT_TRUE(unseen) << "moved to (" << m.x << ", " << m.y << ")";

  // Put on the table, in view; taken away.
  const std::string added = table.Add("builtin:cereal_box");
  EXPECT_EQ(added, "cereal_box");
  ASSERT_EQ(table.Layout().objects.size(), 6u);
  EXPECT_EQ(devices.scene().GeometryProblem(), "");
  const cv::Mat with_box = GrabLeft(devices.cameras());
  EXPECT_TRUE(SameImage(with_box, RenderedAlone(devices.scene(), placed, q)));
  {
    SceneRenderer alone(devices.scene(), placed);
    EXPECT_GT(cv::countNonZero(alone.RenderIds(q, CameraId::kPeripheralLeft) == ObjectId(5)), 500)
        << "it is put where the cameras see it";
  }
  EXPECT_TRUE(table.LetGo(added).warnings.empty()) << "no move of a new object to warn of";
  table.Remove("juice");
  ASSERT_EQ(table.Layout().objects.size(), 5u);
  EXPECT_EQ(table.Layout().Find("juice"), -1);
  EXPECT_TRUE(SameImage(GrabLeft(devices.cameras()), RenderedAlone(devices.scene(), placed, q)))
      << "the objects after the one taken away keep their own appearance";

  // A YCB object, when the data is there: put on the table and saved as the scene file names it.
  if (FindData("ycb/011_banana")) {
    EXPECT_EQ(table.Add("data:ycb/011_banana"), "011_banana");
    const std::string saved = (test::ProcessScratchDir("saccade_hand_scene_") / "scene.json").string();
    devices.SaveScene(saved);
    const Scene reread = ReadSceneFile(saved, head.model);
    ASSERT_FALSE(reread.objects.empty());
    EXPECT_EQ(reread.objects.back().name, "011_banana");
    EXPECT_EQ(reread.objects.back().mesh, "data:ycb/011_banana");
    EXPECT_EQ(LoadScene(reread).GeometryProblem(), "");
  }

  EXPECT_THROW(table.Slide("juice", 1, 0, 0), std::invalid_argument);
  EXPECT_THROW(table.Remove("juice"), std::invalid_argument);
  try {
    table.Add("builtin:no_such_thing");
    ADD_FAILURE() << "an unknown mesh was put on the table";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("builtin:no_such_thing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace saccade::sim
