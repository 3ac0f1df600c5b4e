# The teaching GUI: Dear ImGui 1.86 (Debian's libimgui-dev, backends inside libimgui.a) over GLFW and
# OpenGL 3.3. Depends on the engine only (DESIGN.md rule 3): panels read the SessionController's
# published state and send it commands; app/ wires the devices.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED)

add_library(saccade_ui STATIC
  gui.cpp
  texture.cpp
  overlay.cpp
  camera_views_panel.cpp
  procedure_panel.cpp
  recognition_panel.cpp
  database_panel.cpp
  head_panel.cpp
  parameters_panel.cpp
  log_panel.cpp
  status_file.cpp
)
target_link_libraries(saccade_ui PUBLIC saccade_engine PRIVATE PkgConfig::IMGUI glfw OpenGL::GL ${CMAKE_DL_LIBS})
saccade_warnings(saccade_ui)
