# The simulated head and scenes. saccade_sim_core has no VTK (scenes, meshes, built-in objects,
# teacher, simulated head); saccade_sim adds the VTK offscreen renderer.
add_library(saccade_sim_core STATIC
  mesh.cpp
  builtin_objects.cpp
  footprint.cpp
  scene.cpp
  teacher.cpp
  hand.cpp
  sim_head.cpp
  random_scene.cpp
)
target_link_libraries(saccade_sim_core PUBLIC saccade_engine nlohmann_json::nlohmann_json)
saccade_warnings(saccade_sim_core)

find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel RenderingCore RenderingOpenGL2)
add_library(saccade_sim STATIC renderer.cpp sim_cameras.cpp sim_teacher.cpp sim_devices.cpp)
target_link_libraries(saccade_sim PUBLIC saccade_sim_core PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS saccade_sim MODULES ${VTK_LIBRARIES})
saccade_warnings(saccade_sim)
