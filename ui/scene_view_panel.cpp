#include "ui/scene_view_panel.h"

#include <GLFW/glfw3.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "ui/overlay.h"

namespace saccade::ui {

struct SceneViewPanel::Impl {
  vtkNew<vtkRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkPolyData> points, lines;
  vtkNew<vtkActor> points_actor, lines_actor;
  Texture texture;
  const LearningSnapshot* rendered_snapshot = nullptr;
  Eigen::Vector3d rendered_eye = Eigen::Vector3d::Constant(1e9);
  int width = 0, height = 0;
  double azimuth = 200, elevation = 35, distance = 1.6;  // degrees, degrees, metres
  bool peripheral = true, foveal = true, head = true;
  bool dirty = true;
  std::string error;

  Impl() {
    window->SetOffScreenRendering(1);
    window->SetMultiSamples(0);
    window->AddRenderer(renderer);
    renderer->SetBackground(0.09, 0.09, 0.11);
    vtkNew<vtkPolyDataMapper> pm, lm;
    pm->SetInputData(points);
    lm->SetInputData(lines);
    points_actor->SetMapper(pm);
    points_actor->GetProperty()->SetPointSize(3);
    points_actor->GetProperty()->LightingOff();
    lines_actor->SetMapper(lm);
    lines_actor->GetProperty()->SetLineWidth(1.5);
    lines_actor->GetProperty()->LightingOff();
    renderer->AddActor(points_actor);
    renderer->AddActor(lines_actor);
  }

  static void Colour(vtkUnsignedCharArray* colours, ImU32 c) {
    const unsigned char rgb[3] = {static_cast<unsigned char>(c & 0xff), static_cast<unsigned char>((c >> 8) & 0xff),
                                  static_cast<unsigned char>((c >> 16) & 0xff)};
    colours->InsertNextTypedTuple(rgb);
  }

  void Build(const ControllerState& st) {
    vtkNew<vtkPoints> p;
    vtkNew<vtkCellArray> verts;
    vtkNew<vtkUnsignedCharArray> colours;
    colours->SetNumberOfComponents(3);
    const LearningSnapshot* snap = st.snapshot.get();
    const auto add = [&](const Eigen::Vector3d& x, ImU32 c) {
      const vtkIdType id = p->InsertNextPoint(x.x(), x.y(), x.z());
      verts->InsertNextCell(1, &id);
      Colour(colours, c);
    };
    if (snap) {
      if (peripheral) {
        std::vector<int> hypothesis(snap->peripheral.world.size(), -1);
        if (snap->step == LearningStep::kHypotheses)
          for (const Hypothesis& h : snap->hypotheses)
            for (int i : h.points)
              if (i >= 0 && static_cast<size_t>(i) < hypothesis.size()) hypothesis[static_cast<size_t>(i)] = h.id;
        for (size_t i = 0; i < snap->peripheral.world.size(); ++i)
          add(snap->peripheral.world[i], hypothesis[i] >= 0 ? HypothesisColour(hypothesis[i])
                                                            : StateColour(snap->peripheral.state[i]) & 0x00a0a0a0u);
      }
      if (foveal)
        for (size_t i = 0; i < snap->foveal.world.size(); ++i)
          add(snap->foveal.world[i], StateColour(snap->foveal.state[i]));
    }
    points->SetPoints(p);
    points->SetVerts(verts);
    points->GetPointData()->SetScalars(colours);

    vtkNew<vtkPoints> lp;
    vtkNew<vtkCellArray> segments;
    vtkNew<vtkUnsignedCharArray> lc;
    lc->SetNumberOfComponents(3);
    const auto segment = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, ImU32 c) {
      const vtkIdType ids[2] = {lp->InsertNextPoint(a.data()), lp->InsertNextPoint(b.data())};
      segments->InsertNextCell(2, ids);
      Colour(lc, c);
    };
    // The table: a grid at z = 0 in front of the head.
    for (int i = 0; i <= 10; ++i) {
      const double t = 0.1 * i;
      segment({0.4 + t, -0.5, 0}, {0.4 + t, 0.5, 0}, IM_COL32(70, 70, 80, 255));
      segment({0.4, -0.5 + t, 0}, {1.4, -0.5 + t, 0}, IM_COL32(70, 70, 80, 255));
    }
    if (head && st.devices_ready) {
      for (CameraId cam : kAllCameras) {
        const auto& k = st.intrinsics[static_cast<size_t>(Index(cam))];
        if (k.fx <= 0 || k.fy <= 0) continue;
        const bool fovea = cam == CameraId::kFovealLeft || cam == CameraId::kFovealRight;
        const double depth = fovea ? 0.25 : 0.12;
        const Isometry3d& T = st.world_from_cameras[static_cast<size_t>(Index(cam))];
        const Eigen::Vector3d o = T.translation();
        std::array<Eigen::Vector3d, 4> corner;
        const double xs[2] = {0, static_cast<double>(k.width)}, ys[2] = {0, static_cast<double>(k.height)};
        for (int j = 0; j < 4; ++j) {
          const double u = xs[j == 1 || j == 2], v = ys[j >= 2];
          corner[static_cast<size_t>(j)] =
              T * Eigen::Vector3d((u - k.cx) / k.fx * depth, (v - k.cy) / k.fy * depth, depth);
        }
        const ImU32 c = fovea ? IM_COL32(255, 200, 60, 255) : IM_COL32(120, 180, 255, 255);
        for (int j = 0; j < 4; ++j) {
          segment(o, corner[static_cast<size_t>(j)], c);
          segment(corner[static_cast<size_t>(j)], corner[static_cast<size_t>((j + 1) % 4)], c);
        }
      }
    }
    if (snap && snap->step != LearningStep::kStart && snap->step != LearningStep::kHypotheses) {
      const Eigen::Vector3d g = snap->target;
      const ImU32 red = IM_COL32(255, 60, 60, 255);
      segment(g - Eigen::Vector3d(0.03, 0, 0), g + Eigen::Vector3d(0.03, 0, 0), red);
      segment(g - Eigen::Vector3d(0, 0.03, 0), g + Eigen::Vector3d(0, 0.03, 0), red);
      segment(g - Eigen::Vector3d(0, 0, 0.03), g + Eigen::Vector3d(0, 0, 0.03), red);
    }
    lines->SetPoints(lp);
    lines->SetLines(segments);
    lines->GetCellData()->SetScalars(lc);
  }

  void Render(const ControllerState& st) {
    const LearningSnapshot* snap = st.snapshot.get();
    const Eigen::Vector3d focus = snap && snap->step != LearningStep::kHypotheses && snap->step != LearningStep::kStart
                                      ? snap->target
                                      : Eigen::Vector3d(0.9, 0, 0.05);
    vtkCamera* cam = renderer->GetActiveCamera();
    const double az = azimuth * M_PI / 180, el = elevation * M_PI / 180;
    cam->SetFocalPoint(focus.data());
    cam->SetPosition(focus.x() + distance * std::cos(el) * std::cos(az),
                     focus.y() + distance * std::cos(el) * std::sin(az), focus.z() + distance * std::sin(el));
    cam->SetViewUp(0, 0, 1);
    cam->SetViewAngle(40);
    cam->SetClippingRange(0.02, 10);
    window->SetSize(width, height);
    GLFWwindow* ui_context = glfwGetCurrentContext();
    window->Render();  // (makes VTK's own context current)
    vtkNew<vtkUnsignedCharArray> pixels;
    window->GetPixelData(0, 0, width - 1, height - 1, 0, pixels, 0);
    glfwMakeContextCurrent(ui_context);
    cv::Mat rgb(height, width, CV_8UC3, pixels->GetPointer(0)), bgr;
    cv::flip(rgb, rgb, 0);  // OpenGL rows run bottom-up
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    texture.Upload(bgr);
  }
};

SceneViewPanel::SceneViewPanel() : impl_(std::make_unique<Impl>()) {}
SceneViewPanel::~SceneViewPanel() = default;

void SceneViewPanel::Draw(PanelContext& c) {
  Impl& m = *impl_;
  ImGui::BeginGroup();
  m.dirty |= ImGui::Checkbox("peripheral points", &m.peripheral);
  m.dirty |= ImGui::Checkbox("foveal points", &m.foveal);
  m.dirty |= ImGui::Checkbox("head cameras", &m.head);
  ImGui::TextDisabled("drag: turn\nwheel: zoom");
  ImGui::TextDisabled("blue: peripheral\nyellow: foveal\nred: gaze target");
  if (ImGui::Button("Reset view")) m.azimuth = 200, m.elevation = 35, m.distance = 1.6, m.dirty = true;
  ImGui::EndGroup();
  ImGui::SameLine();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const int w = std::max(64, static_cast<int>(avail.x)), h = std::max(64, static_cast<int>(avail.y));
  if (w != m.width || h != m.height) m.width = w, m.height = h, m.dirty = true;
  // Only a new snapshot or another head posture changes the picture (not every publication).
  const Eigen::Vector3d eye = c.state.world_from_cameras[0].translation();
  if (c.state.snapshot.get() != m.rendered_snapshot || (eye - m.rendered_eye).norm() > 1e-6) m.dirty = true;
  if (m.dirty) {
    m.Build(c.state);
    m.Render(c.state);
    m.rendered_snapshot = c.state.snapshot.get();
    m.rendered_eye = eye;
    m.dirty = false;
  }
  if (m.texture.empty()) return;
  ImGui::Image(m.texture.id(), {static_cast<float>(m.width), static_cast<float>(m.height)});
  Mark(c.shared, "scene_view");
  if (ImGui::IsItemActive() && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0)) {
    const ImVec2 d = ImGui::GetIO().MouseDelta;
    m.azimuth -= d.x * 0.4;
    m.elevation = std::clamp(m.elevation + d.y * 0.4, -5.0, 89.0);
    m.dirty = d.x != 0 || d.y != 0;
  }
  if (ImGui::IsItemHovered() && ImGui::GetIO().MouseWheel != 0) {
    m.distance = std::clamp(m.distance * std::pow(0.9, ImGui::GetIO().MouseWheel), 0.2, 6.0);
    m.dirty = true;
  }
}

}  // namespace saccade::ui
