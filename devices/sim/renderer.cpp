#include "devices/sim/renderer.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkLight.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTexture.h>
#include <vtkUnsignedCharArray.h>
#include <chrono>
#include <cstdlib>
#include <map>
#include <opencv2/imgproc.hpp>

#include "devices/sim/builtin_objects.h"
#include "engine/util/hash.h"
#include "engine/util/timing.h"

namespace saccade::sim {
namespace {

vtkSmartPointer<vtkPolyData> ToPolyData(const TexturedMesh& mesh, bool with_attributes) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.positions.size()));
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto& p = mesh.positions[i];
    points->SetPoint(static_cast<vtkIdType>(i), p.x(), p.y(), p.z());
  }
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->AllocateExact(static_cast<vtkIdType>(mesh.triangles.size()),
                       static_cast<vtkIdType>(3 * mesh.triangles.size()));
  for (const auto& t : mesh.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(cells);
  if (with_attributes) {
    auto normals = vtkSmartPointer<vtkFloatArray>::New();
    normals->SetNumberOfComponents(3);
    normals->SetNumberOfTuples(static_cast<vtkIdType>(mesh.normals.size()));
    for (size_t i = 0; i < mesh.normals.size(); ++i) {
      const float n[3] = {mesh.normals[i].x(), mesh.normals[i].y(), mesh.normals[i].z()};
      normals->SetTypedTuple(static_cast<vtkIdType>(i), n);
    }
    auto tcoords = vtkSmartPointer<vtkFloatArray>::New();
    tcoords->SetNumberOfComponents(2);
    tcoords->SetNumberOfTuples(static_cast<vtkIdType>(mesh.uvs.size()));
    for (size_t i = 0; i < mesh.uvs.size(); ++i) {
      const float uv[2] = {mesh.uvs[i].x(), mesh.uvs[i].y()};
      tcoords->SetTypedTuple(static_cast<vtkIdType>(i), uv);
    }
    poly->GetPointData()->SetNormals(normals);
    poly->GetPointData()->SetTCoords(tcoords);
  }
  return poly;
}

vtkSmartPointer<vtkTexture> ToTexture(const cv::Mat& bgr, bool repeat) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  cv::flip(rgb, rgb, 0);  // VTK images start at the bottom row, as texture coordinates do
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(rgb.cols, rgb.rows, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* dst = static_cast<unsigned char*>(image->GetScalarPointer());
  for (int y = 0; y < rgb.rows; ++y)
    std::memcpy(dst + static_cast<size_t>(y) * rgb.cols * 3, rgb.ptr(y), static_cast<size_t>(rgb.cols) * 3);
  auto texture = vtkSmartPointer<vtkTexture>::New();
  texture->SetInputData(image);
  texture->InterpolateOn();
  texture->MipmapOff();
  texture->SetRepeat(repeat);
  texture->SetEdgeClamp(!repeat);
  return texture;
}

vtkSmartPointer<vtkMatrix4x4> ToVtk(const Isometry3d& t) {
  auto m = vtkSmartPointer<vtkMatrix4x4>::New();
  const Eigen::Matrix4d e = t.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m->SetElement(r, c, e(r, c));
  return m;
}

/// A flat quad (two triangles) with texture coordinates scaled by `repeat`.
TexturedMesh Quad(const Eigen::Vector3f& origin, const Eigen::Vector3f& u, const Eigen::Vector3f& v, float repeat_u,
                  float repeat_v) {
  TexturedMesh q;
  q.positions = {origin, origin + u, origin + u + v, origin + v};
  const Eigen::Vector3f n = u.cross(v).normalized();
  q.normals = {n, n, n, n};
  q.uvs = {{0, 0}, {repeat_u, 0}, {repeat_u, repeat_v}, {0, repeat_v}};
  q.triangles = {{0, 1, 2}, {0, 2, 3}};
  return q;
}

}  // namespace

void RendererOptions::Check() const {
  if (!(near_clip > 0 && far_clip > near_clip)) throw std::invalid_argument("renderer: need 0 < near_clip < far_clip");
}

bool HaveDisplay() {
  const char* display = std::getenv("DISPLAY");
  return display && *display;
}

struct SceneRenderer::Impl {
  Head head;
  RendererOptions options;
  uint64_t seed = 0;
  double noise = 0;
  int cell_w = 0, cell_h = 0;
  /// Texel density of the peripheral cameras relative to the foveal ones (about 1/3).
  double peripheral_scale = 1.0;
  vtkSmartPointer<vtkRenderWindow> window;
  std::array<vtkSmartPointer<vtkRenderer>, kNumCameras> renderers;
  /// Colour actors per camera class (0 peripheral, 1 foveal): each class samples textures sized
  /// to what it resolves, so bilinear filtering suffices (trilinear mipmapping costs llvmpipe half
  /// of the colour pass). Static background first, then the objects.
  std::array<std::vector<vtkSmartPointer<vtkActor>>, 2> color_actors;
  /// Flat id actors of the objects only: the static background needs no id pass (it never
  /// occludes an object); its pixels are those the colour pass covered and no object did.
  std::vector<vtkSmartPointer<vtkActor>> id_actors;
  size_t first_object_actor = 0;
  std::vector<std::array<double, 3>> object_poses;  // x, y, yaw (for the noise seed)

  static int CameraClass(int camera) {
    return camera == Index(CameraId::kFovealLeft) || camera == Index(CameraId::kFovealRight) ? 1 : 0;
  }

  void AddColorActors(const vtkSmartPointer<vtkPolyData>& full, const cv::Mat& texture, bool repeat, double ambient) {
    cv::Mat small;
    cv::resize(texture, small, cv::Size(), peripheral_scale, peripheral_scale, cv::INTER_AREA);
    const std::array<vtkSmartPointer<vtkTexture>, 2> textures = {ToTexture(small, repeat), ToTexture(texture, repeat)};
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputData(full);
    mapper->ScalarVisibilityOff();
    for (int c = 0; c < 2; ++c) {
      auto actor = vtkSmartPointer<vtkActor>::New();
      actor->SetMapper(mapper);
      actor->SetTexture(textures[static_cast<size_t>(c)]);
      actor->GetProperty()->SetAmbient(ambient);
      actor->GetProperty()->SetDiffuse(0.85);
      actor->GetProperty()->SetSpecular(0.08);
      actor->GetProperty()->SetSpecularPower(25);
      actor->GetProperty()->SetColor(1, 1, 1);
      actor->GetProperty()->SetBackfaceCulling(options.cull_back_faces);
      for (int i = 0; i < kNumCameras; ++i) {
        if (CameraClass(i) == c) renderers[static_cast<size_t>(i)]->AddActor(actor);
      }
      color_actors[static_cast<size_t>(c)].push_back(actor);
    }
  }

  void AddIdActor(const vtkSmartPointer<vtkPolyData>& bare, uint16_t id) {
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputData(bare);
    mapper->ScalarVisibilityOff();
    auto flat = vtkSmartPointer<vtkActor>::New();
    flat->SetMapper(mapper);
    vtkProperty* p = flat->GetProperty();
    p->LightingOff();
    p->SetAmbient(1.0);
    p->SetDiffuse(0.0);
    p->SetSpecular(0.0);
    SetIdColour(flat, id);
    p->SetBackfaceCulling(options.cull_back_faces);
    flat->VisibilityOff();
    for (auto& r : renderers) r->AddActor(flat);
    id_actors.push_back(flat);
  }

  void SetIdColour(vtkActor* actor, uint16_t id) {
    actor->GetProperty()->SetColor((id & 0xff) / 255.0, ((id >> 8) & 0xff) / 255.0, 0.0);
  }

  void SetPass(bool id_pass) {
    for (auto& actors : color_actors)
      for (auto& a : actors) a->SetVisibility(!id_pass);
    for (auto& a : id_actors) a->SetVisibility(id_pass);
  }
};

SceneRenderer::SceneRenderer(const LoadedScene& loaded, const Head& head, RendererOptions options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  if (!HaveDisplay()) {
    throw RenderError(
        "the simulator renders with VTK offscreen, which needs an X display, and DISPLAY is not set; "
        "run under Xvfb, e.g. xvfb-run -a -s \"-screen 0 1280x800x24\" <command>");
  }
  Impl& m = *impl_;
  m.head = head;
  m.head.world_from_base = loaded.scene.WorldFromHeadBase();
  m.options = options;
  m.seed = loaded.scene.seed;
  m.noise = loaded.scene.camera_noise;
  for (const auto& k : head.intrinsics) {
    k.Check();
    m.cell_w = std::max(m.cell_w, k.width);
    m.cell_h = std::max(m.cell_h, k.height);
  }
  const double fx_peripheral = 0.5 * (head.intrinsics[Index(CameraId::kPeripheralLeft)].fx +
                                      head.intrinsics[Index(CameraId::kPeripheralRight)].fx);
  const double fx_foveal =
      0.5 * (head.intrinsics[Index(CameraId::kFovealLeft)].fx + head.intrinsics[Index(CameraId::kFovealRight)].fx);
  m.peripheral_scale = std::clamp(fx_peripheral / fx_foveal, 0.05, 1.0);
  m.window = vtkSmartPointer<vtkRenderWindow>::New();
  m.window->SetOffScreenRendering(1);
  m.window->SetMultiSamples(0);
  m.window->SetSize(2 * m.cell_w, 2 * m.cell_h);
  for (int i = 0; i < kNumCameras; ++i) {
    auto r = vtkSmartPointer<vtkRenderer>::New();
    const auto& k = head.intrinsics[static_cast<size_t>(i)];
    const int col = i % 2, row = i / 2;  // row 0 at the top of the window
    const double x0 = static_cast<double>(col * m.cell_w) / (2 * m.cell_w);
    const double y0 = static_cast<double>((1 - row) * m.cell_h) / (2 * m.cell_h);
    r->SetViewport(x0, y0, x0 + static_cast<double>(k.width) / (2 * m.cell_w),
                   y0 + static_cast<double>(k.height) / (2 * m.cell_h));
    r->SetBackground(0, 0, 0);
    r->AutomaticLightCreationOff();
    r->SetUseFXAA(false);
    r->TwoSidedLightingOn();
    for (const auto& l : loaded.scene.lights) {
      auto light = vtkSmartPointer<vtkLight>::New();
      light->SetLightTypeToSceneLight();
      light->SetPositional(false);
      light->SetPosition(l.position.x(), l.position.y(), l.position.z());
      light->SetFocalPoint(loaded.scene.table.center.x(), loaded.scene.table.center.y(), 0.0);
      light->SetIntensity(l.intensity);
      r->AddLight(light);
    }
    m.window->AddRenderer(r);
    m.renderers[static_cast<size_t>(i)] = r;
  }

  const SceneTable& table = loaded.scene.table;
  // Table top: wood texture, 0.5 m per repeat.
  {
    const Eigen::Vector3f origin(static_cast<float>(table.Min().x()), static_cast<float>(table.Min().y()), 0.f);
    const TexturedMesh quad = Quad(origin, Eigen::Vector3f(static_cast<float>(table.size.x()), 0, 0),
                                   Eigen::Vector3f(0, static_cast<float>(table.size.y()), 0),
                                   static_cast<float>(table.size.x() / 0.5), static_cast<float>(table.size.y() / 0.5));
    cv::Mat texture = table.texture == "wood" ? MakeWoodTexture(1024, static_cast<unsigned>(loaded.scene.seed))
                                              : cv::Mat(8, 8, CV_8UC3, cv::Scalar(150, 160, 170));
    m.AddColorActors(ToPolyData(quad, true), texture, true, loaded.scene.ambient);
  }
  if (loaded.scene.backdrop.enabled) {
    const float width = static_cast<float>(table.size.y() + 3.0);
    const float height = static_cast<float>(loaded.scene.backdrop.height + 0.8);
    const Eigen::Vector3f origin(static_cast<float>(loaded.scene.backdrop.distance),
                                 static_cast<float>(table.center.y() + width / 2), -0.8f);
    const TexturedMesh quad = Quad(origin, Eigen::Vector3f(0, -width, 0), Eigen::Vector3f(0, 0, height), 1.f, 1.f);
    const cv::Mat texture = MakeBackdropTexture(cv::Size(static_cast<int>(width * 600), static_cast<int>(height * 600)),
                                                static_cast<unsigned>(loaded.scene.seed) + 17u);
    m.AddColorActors(ToPolyData(quad, true), texture, false, loaded.scene.ambient);
  }
  m.first_object_actor = m.color_actors[0].size();
  for (size_t i = 0; i < loaded.meshes.size(); ++i) {
    // Each object gets its own actors; VTK uploads a mesh or texture per mapper and texture, and
    // scenes rarely hold the same mesh twice.
    const TexturedMesh& mesh = *loaded.meshes[i];
    m.AddColorActors(ToPolyData(mesh, true), mesh.texture, false, loaded.scene.ambient);
    m.AddIdActor(ToPolyData(mesh, false), ObjectId(i));
  }
  UpdateObjectPoses(loaded);
}

SceneRenderer::~SceneRenderer() = default;

void SceneRenderer::UpdateObjectPoses(const LoadedScene& loaded) {
  Impl& m = *impl_;
  if (loaded.scene.objects.size() != m.id_actors.size()) {
    throw RenderError("renderer: the scene's objects changed; build a new renderer");
  }
  m.object_poses.clear();
  for (size_t i = 0; i < loaded.scene.objects.size(); ++i) {
    auto matrix = ToVtk(loaded.WorldFromObject(i));
    for (auto& actors : m.color_actors) actors[m.first_object_actor + i]->SetUserMatrix(matrix);
    m.id_actors[i]->SetUserMatrix(matrix);
    const auto& o = loaded.scene.objects[i];
    m.object_poses.push_back({o.x, o.y, o.yaw});
  }
}

void SceneRenderer::AddLastObject(const LoadedScene& loaded) {
  Impl& m = *impl_;
  if (loaded.meshes.size() != m.id_actors.size() + 1)
    throw RenderError("renderer: AddLastObject needs the scene with exactly one object more");
  const TexturedMesh& mesh = *loaded.meshes.back();
  m.AddColorActors(ToPolyData(mesh, true), mesh.texture, false, loaded.scene.ambient);
  m.AddIdActor(ToPolyData(mesh, false), ObjectId(loaded.meshes.size() - 1));
  UpdateObjectPoses(loaded);
}

void SceneRenderer::RemoveObject(size_t index, const LoadedScene& loaded) {
  Impl& m = *impl_;
  if (index >= m.id_actors.size() || loaded.scene.objects.size() + 1 != m.id_actors.size())
    throw RenderError("renderer: RemoveObject needs the scene with object " + std::to_string(index) + " taken out");
  for (size_t c = 0; c < m.color_actors.size(); ++c) {
    auto& actors = m.color_actors[c];
    const auto it = actors.begin() + static_cast<long>(m.first_object_actor + index);
    for (auto& r : m.renderers) r->RemoveActor(*it);
    actors.erase(it);
  }
  for (auto& r : m.renderers) r->RemoveActor(m.id_actors[index]);
  m.id_actors.erase(m.id_actors.begin() + static_cast<long>(index));
  for (size_t i = index; i < m.id_actors.size(); ++i) m.SetIdColour(m.id_actors[i], ObjectId(i));
  UpdateObjectPoses(loaded);
}

// Points each camera of the window's 2x2 grid as the head's camera at `world_from_camera`.
void SceneRenderer::SetCameras(const std::array<Isometry3d, kNumCameras>& world_from_camera) {
  Impl& m = *impl_;
  const double n = m.options.near_clip, f = m.options.far_clip;
  for (int i = 0; i < kNumCameras; ++i) {
    const auto& k = m.head.intrinsics[static_cast<size_t>(i)];
    const Isometry3d& world_from_cam = world_from_camera[static_cast<size_t>(i)];
    const Eigen::Vector3d centre = world_from_cam.translation();
    const Eigen::Vector3d forward = world_from_cam.linear().col(2), down = world_from_cam.linear().col(1);
    vtkCamera* cam = m.renderers[static_cast<size_t>(i)]->GetActiveCamera();
    cam->SetPosition(centre.data());
    const Eigen::Vector3d focal = centre + forward;
    cam->SetFocalPoint(focal.data());
    const Eigen::Vector3d up = -down;
    cam->SetViewUp(up.data());
    // OpenGL projection of the pinhole: pixel u (centre of pixel 0 at 0) maps to NDC
    // 2 (u + 0.5) / W - 1, image row v maps to 1 - 2 (v + 0.5) / H (OpenGL rows go up).
    vtkNew<vtkMatrix4x4> p;
    p->Zero();
    p->SetElement(0, 0, 2 * k.fx / k.width);
    p->SetElement(0, 2, 1 - 2 * (k.cx + 0.5) / k.width);
    p->SetElement(1, 1, 2 * k.fy / k.height);
    p->SetElement(1, 2, 2 * (k.cy + 0.5) / k.height - 1);
    p->SetElement(2, 2, -(f + n) / (f - n));
    p->SetElement(2, 3, -2 * f * n / (f - n));
    p->SetElement(3, 2, -1);
    cam->SetExplicitProjectionTransformMatrix(p);
    cam->UseExplicitProjectionTransformMatrixOn();
    cam->SetClippingRange(n, f);
  }
}

RenderedFrames SceneRenderer::Render(const JointState& q, bool ground_truth) {
  Impl& m = *impl_;
  m.head.model.CheckJointState(q);
  const auto t0 = SteadyClock::now();
  RenderedFrames out;
  out.joints = q;
  out.world_from_camera = m.head.WorldFromCameras(q);
  const double n = m.options.near_clip, f = m.options.far_clip;
  SetCameras(out.world_from_camera);
  const int width = 2 * m.cell_w, height = 2 * m.cell_h;
  vtkNew<vtkUnsignedCharArray> pixels;
  auto grab_rgb = [&]() {
    m.window->GetPixelData(0, 0, width - 1, height - 1, 0, pixels, 0);
    return cv::Mat(height, width, CV_8UC3, pixels->GetPointer(0));
  };
  auto cell = [&](const cv::Mat& whole, int i) {
    const auto& k = m.head.intrinsics[static_cast<size_t>(i)];
    const int col = i % 2, row = i / 2;
    // OpenGL rows run bottom-up: camera `row` 0 occupies the upper half of the window.
    const int gl_y0 = (1 - row) * m.cell_h;
    cv::Mat block = whole(cv::Rect(col * m.cell_w, gl_y0, k.width, k.height));
    cv::Mat flipped;
    cv::flip(block, flipped, 0);
    return flipped;
  };

  m.SetPass(false);
  m.window->Render();
  const auto t1 = SteadyClock::now();
  const cv::Mat rgb = grab_rgb();
  vtkNew<vtkFloatArray> zbuffer;
  if (ground_truth) m.window->GetZbufferData(0, 0, width - 1, height - 1, zbuffer);
  for (int i = 0; i < kNumCameras; ++i) {
    cv::Mat color;
    cv::cvtColor(cell(rgb, i), color, cv::COLOR_RGB2BGR);
    if (m.noise > 0) {
      uint64_t h = Fnv1a(static_cast<double>(m.seed), 0x5AC0ADEull + static_cast<uint64_t>(i));
      for (double v : q) h = Fnv1a(v, h);
      for (const auto& pose : m.object_poses)
        for (double v : pose) h = Fnv1a(v, h);
      cv::RNG rng(h);
      cv::Mat noise(color.size(), CV_16SC3);
      rng.fill(noise, cv::RNG::NORMAL, 0, m.noise);
      cv::Mat sum;
      color.convertTo(sum, CV_16SC3);
      sum += noise;
      sum.convertTo(color, CV_8UC3);
    }
    out.cameras[static_cast<size_t>(i)].color = color;
  }
  const auto t2 = SteadyClock::now();
  double id_ms = 0, read_ms = MsBetween(t1, t2);
  if (ground_truth) {
    m.SetPass(true);
    m.window->Render();
    const auto t3 = SteadyClock::now();
    const cv::Mat ids_rgb = grab_rgb();
    // Depth of the whole scene from the colour pass; object ids from the id pass.
    const cv::Mat z(height, width, CV_32F, zbuffer->GetPointer(0));
    for (int i = 0; i < kNumCameras; ++i) {
      const cv::Mat id_rgb = cell(ids_rgb, i), zc = cell(z, i);
      cv::Mat ids(id_rgb.size(), CV_16UC1), depth(id_rgb.size(), CV_32FC1);
      for (int y = 0; y < ids.rows; ++y) {
        const cv::Vec3b* src = id_rgb.ptr<cv::Vec3b>(y);
        const float* zs = zc.ptr<float>(y);
        auto* id_row = ids.ptr<uint16_t>(y);
        auto* d_row = depth.ptr<float>(y);
        for (int x = 0; x < ids.cols; ++x) {
          const double zb = zs[x];
          const auto object = static_cast<uint16_t>(src[x][0] | (src[x][1] << 8));
          id_row[x] = object != 0 ? object : zb < 1.0 ? kIdBackground : kIdNothing;
          d_row[x] = zb >= 1.0 ? 0.0f : static_cast<float>(2 * f * n / ((f + n) - (2 * zb - 1) * (f - n)));
        }
      }
      out.cameras[static_cast<size_t>(i)].ids = ids;
      out.cameras[static_cast<size_t>(i)].depth = depth;
    }
    m.SetPass(false);
    const auto t4 = SteadyClock::now();
    id_ms = MsBetween(t2, t3);
    read_ms += MsBetween(t3, t4);
  }
  out.timings.color_ms = MsBetween(t0, t1);
  out.timings.id_ms = id_ms;
  out.timings.readback_ms = read_ms;
  out.timings.total_ms = MsBetween(t0, SteadyClock::now());
  return out;
}

cv::Mat SceneRenderer::RenderIds(const JointState& q, CameraId camera) {
  Impl& m = *impl_;
  m.head.model.CheckJointState(q);
  SetCameras(m.head.WorldFromCameras(q));
  const int width = 2 * m.cell_w, height = 2 * m.cell_h;
  m.SetPass(true);
  m.window->Render();
  vtkNew<vtkUnsignedCharArray> pixels;
  m.window->GetPixelData(0, 0, width - 1, height - 1, 0, pixels, 0);
  m.SetPass(false);
  const cv::Mat whole(height, width, CV_8UC3, pixels->GetPointer(0));
  const int i = Index(camera);
  const auto& k = m.head.intrinsics[static_cast<size_t>(i)];
  const int col = i % 2, row = i / 2;
  cv::Mat block;
  cv::flip(whole(cv::Rect(col * m.cell_w, (1 - row) * m.cell_h, k.width, k.height)), block, 0);
  cv::Mat ids(block.size(), CV_16UC1);
  for (int y = 0; y < ids.rows; ++y) {
    const cv::Vec3b* src = block.ptr<cv::Vec3b>(y);
    auto* id_row = ids.ptr<uint16_t>(y);
    for (int x = 0; x < ids.cols; ++x) id_row[x] = static_cast<uint16_t>(src[x][0] | (src[x][1] << 8));
  }
  return ids;
}

}  // namespace saccade::sim
