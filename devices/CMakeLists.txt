# Implementations of the session's ports. The replay of recorded sessions (camera/) needs only
# the engine; the simulator (sim/) needs VTK and is built with SACCADE_BUILD_DEVICES.
add_subdirectory(camera)
if(SACCADE_BUILD_DEVICES)
  add_subdirectory(sim)
endif()
