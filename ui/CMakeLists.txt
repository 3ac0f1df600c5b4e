# The teaching GUI: Dear ImGui 1.86 (Debian's libimgui-dev, backends inside libimgui.a) over GLFW and
# OpenGL 3.3. Depends on the engine only (docs/architecture.md, Rules, 3): panels read the SessionController's
# published state and send it commands; app/ wires the devices.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel RenderingCore RenderingOpenGL2)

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
  scene_view_panel.cpp
  table_panel.cpp
)
target_link_libraries(saccade_ui PUBLIC saccade_engine PRIVATE PkgConfig::IMGUI glfw OpenGL::GL ${VTK_LIBRARIES}
                      ${CMAKE_DL_LIBS})
vtk_module_autoinit(TARGETS saccade_ui MODULES ${VTK_LIBRARIES})
saccade_warnings(saccade_ui)
