#include "ui/gui.h"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "engine/util/timing.h"
#include "ui/camera_views_panel.h"
#include "ui/database_panel.h"
#include "ui/frame_pacer.h"
#include "ui/head_panel.h"
#include "ui/layout.h"
#include "ui/log_panel.h"
#include "ui/parameters_panel.h"
#include "ui/procedure_panel.h"
#include "ui/recognition_panel.h"
#include "ui/scene_view_panel.h"
#include "ui/status_file.h"
#include "ui/table_panel.h"

namespace saccade::ui {

namespace {
// Keys pressed since the last frame, with their modifiers, from GLFW's key callback: ImGui 1.86
// keeps only whether a key is down at the frame, and loses a press and release that both fall
// between two frames (a quick tap, or xdotool's key).
struct KeyPress {
  int key, mods;
};
std::vector<KeyPress> pending_keys, frame_keys;
// Whether an input or window event arrived since the loop last looked (frame_pacer.h: the window
// draws only when something can have changed). Set by GLFW's callbacks on the UI thread.
bool input_seen = false;

void OnKey(GLFWwindow*, int key, int, int action, int mods) {
  input_seen = true;
  if (action == GLFW_PRESS) pending_keys.push_back({key, mods});
}

/// Every other input and window event, before Dear ImGui's backend installs its own callbacks
/// (which call these in turn).
void WatchInput(GLFWwindow* window) {
  glfwSetCharCallback(window, [](GLFWwindow*, unsigned) { input_seen = true; });
  glfwSetMouseButtonCallback(window, [](GLFWwindow*, int, int, int) { input_seen = true; });
  glfwSetCursorPosCallback(window, [](GLFWwindow*, double, double) { input_seen = true; });
  glfwSetScrollCallback(window, [](GLFWwindow*, double, double) { input_seen = true; });
  glfwSetCursorEnterCallback(window, [](GLFWwindow*, int) { input_seen = true; });
  glfwSetWindowFocusCallback(window, [](GLFWwindow*, int) { input_seen = true; });
  glfwSetFramebufferSizeCallback(window, [](GLFWwindow*, int, int) { input_seen = true; });
  glfwSetWindowRefreshCallback(window, [](GLFWwindow*) { input_seen = true; });
}
}  // namespace

bool KeyPressed(const PanelContext& c, int key) {
  if (!c.shared.keys_enabled || key < 0) return false;
  for (const KeyPress& k : frame_keys)
    if (k.key == key && (k.mods & (GLFW_MOD_CONTROL | GLFW_MOD_ALT | GLFW_MOD_SUPER)) == 0) return true;
  return false;
}

bool TypedKey(int key) {
  for (const KeyPress& k : frame_keys)
    if (k.key == key) return true;
  return false;
}

bool CtrlKeyPressed(int key) {
  for (const KeyPress& k : frame_keys)
    if (k.key == key && (k.mods & GLFW_MOD_CONTROL)) return true;
  return false;
}

void Mark(UiShared& shared, const char* name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  shared.widgets[name] = {(a.x + b.x) / 2, (a.y + b.y) / 2};
  shared.rects[name] = {a.x, a.y, b.x, b.y};
}

void MarkField(UiShared& shared, const char* name) {
  Mark(shared, name);
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  shared.widgets[name] = {a.x + 12, (a.y + b.y) / 2};
}

namespace {

std::string glfw_error;

void OnGlfwError(int code, const char* description) {
  glfw_error = "GLFW error " + std::to_string(code) + ": " + (description ? description : "");
}

/// The bottom tabs: log, database, table, 3-D view, head, parameters.
class BottomTabs {
 public:
  void Draw(PanelContext& c) {
    // The database browser and the 3-D view need room: with their tab open the bottom region takes
    // the lower half of the window and the others shrink (layout.h).
    PlaceWindow(Region::kBottom, c.shared.tall_bottom);
    ImGui::Begin("##bottom", nullptr, kFixedWindow | ImGuiWindowFlags_NoTitleBar);
    bool tall = false;
    if (ImGui::BeginTabBar("tabs")) {
      Tab(c, "Log", "tab_log", [&] { log_.Draw(c); });
      Tab(c, "Database", "tab_database", [&] {
        database_.Draw(c);
        tall = true;
      });
      Tab(c, "Table", "tab_table", [&] {
        table_.Draw(c);
        tall = true;
      });
      Tab(c, "3-D view", "tab_3d", [&] {
        scene_.Draw(c);
        tall = true;
      });
      Tab(c, "Head and devices", "tab_head", [&] { head_.Draw(c); });
      Tab(c, "Parameters", "tab_parameters", [&] {
        parameters_.Draw(c);
        tall = true;
      });
      ImGui::EndTabBar();
    }
    ImGui::End();
    c.shared.tall_bottom = tall;  // (the layout of the next frame)
  }

 private:
  template <typename F>
  void Tab(PanelContext& c, const char* label, const char* mark, F draw) {
    const bool open = ImGui::BeginTabItem(label);
    Mark(c.shared, mark);
    if (open) {
      draw();
      ImGui::EndTabItem();
    }
  }
  LogPanel log_;
  DatabasePanel database_;
  HeadPanel head_;
  ParametersPanel parameters_;
  SceneViewPanel scene_;
  TablePanel table_;
};

}  // namespace

int RunGui(SessionController& controller, GuiOptions options) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) {
    std::fprintf(stderr,
                 "saccade gui: no X display (DISPLAY is not set): run it on a desktop, or under "
                 "xvfb-run -a -s \"-screen 0 1280x800x24\"\n");
    return 1;
  }
  glfwSetErrorCallback(OnGlfwError);
  if (!glfwInit()) {
    std::fprintf(stderr, "saccade gui: cannot start GLFW on display %s: %s\n", display, glfw_error.c_str());
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  // The desktop entry's StartupWMClass: the menu finds the window it started by this name.
  glfwWindowHintString(GLFW_X11_CLASS_NAME, "saccade");
  glfwWindowHintString(GLFW_X11_INSTANCE_NAME, "saccade");
  GLFWwindow* window = glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "saccade gui: cannot open an OpenGL 3.3 window on display %s: %s\n", display,
                 glfw_error.c_str());
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);

  // Before ImGui's backend installs its callbacks, which then call these too.
  glfwSetKeyCallback(window, OnKey);
  WatchInput(window);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330");

  {
    UiShared shared;
    shared.options = &options;
    shared.parameters = options.session;
    shared.scene = options.scene;
    shared.database = controller.State()->database;
    CameraViewsPanel cameras;
    ProcedurePanel procedure;
    RecognitionPanel recognition;
    BottomTabs bottom;
    FrameTimes frames;
    uint64_t written_generation = ~0ull;
    std::string written_extra;
    auto last_write = SteadyClock::now();
    bool database_known = !shared.database.empty();
    FramePacer pacer;
    const auto start = SteadyClock::now();
    auto seconds = [&start](std::chrono::steady_clock::time_point t) {
      return std::chrono::duration<double>(t - start).count();
    };

    while (!glfwWindowShouldClose(window) && !shared.quit) {
      glfwWaitEventsTimeout(pacer.WaitSeconds(seconds(SteadyClock::now())));
      const std::shared_ptr<const ControllerState> state = controller.State();
      const FrameCause cause{input_seen, state->generation, state->busy, io.WantTextInput};
      input_seen = false;
      const auto t0 = SteadyClock::now();
      if (!pacer.Due(cause, seconds(t0))) continue;
      frame_keys.swap(pending_keys);
      pending_keys.clear();
      if (!database_known && !state->database.empty()) shared.database = state->database, database_known = true;
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      shared.keys_enabled = !io.WantTextInput;
      shared.widgets.clear();
      shared.rects.clear();
      PanelContext c{*state, controller, shared};
      if (CtrlKeyPressed('Q')) shared.quit = true;
      cameras.Draw(c);
      procedure.Draw(c);
      if (!shared.tall_bottom) recognition.Draw(c);
      bottom.Draw(c);
      ImGui::Render();
      int w = 0, h = 0;
      glfwGetFramebufferSize(window, &w, &h);
      glViewport(0, 0, w, h);
      // The windows draw no background of their own (ImGuiWindowFlags_NoBackground): the clear is
      // theirs. Blending a full-screen background costs llvmpipe about 10 ms a frame.
      const ImVec4 bg = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
      glClearColor(bg.x, bg.y, bg.z, 1);
      glClear(GL_COLOR_BUFFER_BIT);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      glfwSwapBuffers(window);
      const auto t1 = SteadyClock::now();
      pacer.Drawn(seconds(t1));
      (state->busy ? frames.busy_ms : frames.idle_ms).push_back(MsBetween(t0, t1));
      if (!shared.dragged.empty()) frames.drag_ms.push_back(MsBetween(t0, t1));

      if (!options.status_file.empty()) {
        // What the status shows beyond the controller's state: the selection, the placed
        // hypotheses and controls, the parameters' error.
        std::string extra = std::to_string(shared.selected_hypothesis) + "|" + shared.parameters_error + "|";
        for (const auto& [name, at] : shared.widgets)
          extra +=
              name + ":" + std::to_string(static_cast<int>(at.x)) + "," + std::to_string(static_cast<int>(at.y)) + ";";
        extra += shared.dragged + "|";
        for (const PlacedHypothesis& p : shared.placed)
          extra += std::to_string(p.id) + "@" + std::to_string(static_cast<int>(p.screen.x)) + "," +
                   std::to_string(static_cast<int>(p.screen.y)) + ";";
        if (state->generation != written_generation || extra != written_extra ||
            t1 - last_write > std::chrono::seconds(1)) {
          WriteStatusFile(options.status_file, *state, shared, frames);
          written_generation = state->generation;
          written_extra = extra;
          last_write = t1;
        }
      }
    }
    if (!options.status_file.empty()) WriteStatusFile(options.status_file, *controller.State(), shared, frames);
    std::printf(
        "frame time while the engine worked: median %.1f ms, 95th percentile %.1f ms (%zu frames); idle: median "
        "%.1f ms (%zu frames)\n",
        FrameTimes::Quantile(frames.busy_ms, 0.5), FrameTimes::Quantile(frames.busy_ms, 0.95), frames.busy_ms.size(),
        FrameTimes::Quantile(frames.idle_ms, 0.5), frames.idle_ms.size());
  }  // the textures go while the context is current

  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return 0;
}

}  // namespace saccade::ui
