# Real head controllers over USB (libusb): the Pololu Maestro. The protocol (maestro_protocol) is
# pure and unit-tested; the transport is an interface (usb.h) that tests replace with fakes.
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
add_library(saccade_head STATIC maestro_protocol.cpp usb.cpp libusb_bus.cpp maestro_head.cpp)
target_link_libraries(saccade_head PUBLIC saccade_engine PRIVATE PkgConfig::LIBUSB)
saccade_warnings(saccade_head)
