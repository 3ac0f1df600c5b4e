# Cameras that are not simulated: for now, the replay of recorded sessions.
add_library(saccade_camera STATIC replay.cpp)
target_link_libraries(saccade_camera PUBLIC saccade_engine)
saccade_warnings(saccade_camera)
