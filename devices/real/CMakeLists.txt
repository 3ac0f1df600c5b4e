# A real head from a device file: the head controller (head/) and the cameras (camera/).
add_library(saccade_real STATIC device_file.cpp real_devices.cpp)
target_link_libraries(saccade_real PUBLIC saccade_head saccade_capture nlohmann_json::nlohmann_json)
saccade_warnings(saccade_real)
