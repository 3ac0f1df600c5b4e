# Implementations of the session's ports. The replay of recorded sessions (camera/) needs only
# the engine; the simulator (sim/), the real cameras (camera/, VideoCapture), the head controllers
# (head/, libusb) and the device file (real/) are built with SACCADE_BUILD_DEVICES.
add_subdirectory(camera)
if(SACCADE_BUILD_DEVICES)
  add_subdirectory(sim)
  add_subdirectory(head)
  add_subdirectory(real)
endif()
