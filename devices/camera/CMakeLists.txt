# The replay of recorded sessions (engine only), and with the devices the real cameras through
# OpenCV's VideoCapture (V4L2).
add_library(saccade_camera STATIC replay.cpp)
target_link_libraries(saccade_camera PUBLIC saccade_engine)
saccade_warnings(saccade_camera)

if(SACCADE_BUILD_DEVICES)
  find_package(OpenCV 4 REQUIRED COMPONENTS videoio)
  add_library(saccade_capture STATIC capture_cameras.cpp)
  target_link_libraries(saccade_capture PUBLIC saccade_engine PRIVATE opencv_videoio spdlog::spdlog)
  saccade_warnings(saccade_capture)
endif()
