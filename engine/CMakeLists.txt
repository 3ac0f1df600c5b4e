# The method. Links only OpenCV, Eigen, SQLite, urdfdom, spdlog and nlohmann-json (docs/architecture.md, Rules, 1): no VTK, GLFW,
# ImGui or libusb may appear here; tests/check_layering.cmake verifies it on every build.
add_library(saccade_engine STATIC
  geometry/camera.cpp
  geometry/calibration_io.cpp
  geometry/head_model.cpp
  geometry/gaze.cpp
  geometry/rigid.cpp
  geometry/stereo.cpp
  geometry/stereo_calibrator.cpp
  features/features.cpp
  features/stereo_matcher.cpp
  hypotheses/surfaces.cpp
  hypotheses/xmeans.cpp
  hypotheses/hypotheses.cpp
  hypotheses/change.cpp
  hypotheses/parallax.cpp
  hypotheses/moved_segment.cpp
  hypotheses/perception.cpp
  recognition/recognition.cpp
  recognition/image_views.cpp
  store/store.cpp
  store/recheck.cpp
  session/arrangement.cpp
  session/controller.cpp
  session/learning.cpp
  session/motion.cpp
  session/object_views.cpp
  session/point_sets.cpp
  session/subject.cpp
  session/learned_views.cpp
  session/look.cpp
  session/recording.cpp
  validation/accumulation.cpp
  validation/validation.cpp
  validation/image_tracking.cpp
  util/pfm.cpp
  util/data_dir.cpp
)
target_include_directories(saccade_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(saccade_engine PUBLIC ${OpenCV_LIBS} Eigen3::Eigen spdlog::spdlog PkgConfig::URDFDOM
                      nlohmann_json::nlohmann_json SQLite::SQLite3)
target_compile_definitions(saccade_engine PUBLIC
  SACCADE_DEFAULT_DATA_DIR="${SACCADE_DATA_DIR}"
  SACCADE_SOURCE_ASSETS_DIR="${SACCADE_ASSETS_DIR}"
  SACCADE_VERSION="${PROJECT_VERSION}")
saccade_warnings(saccade_engine)
