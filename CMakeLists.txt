cmake_minimum_required(VERSION 3.25)
project(saccade VERSION 0.1.0 DESCRIPTION "Object learning with a foveated stereo head" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# RelWithDebInfo (the default) with -g1 unless the flags were set: line tables and function names,
# which backtraces, sanitizer reports and profilers need, without the full debug info that is a
# quarter of the compile time; a debugger session wants -DCMAKE_BUILD_TYPE=Debug.
foreach(lang C CXX)
  if(CMAKE_${lang}_FLAGS_RELWITHDEBINFO STREQUAL "-O2 -g -DNDEBUG")
    set(CMAKE_${lang}_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING
        "Flags used by the ${lang} compiler during RelWithDebInfo builds." FORCE)
  endif()
endforeach()

option(SACCADE_BUILD_UI "Build the Dear ImGui teaching program (GLFW, OpenGL, VTK)" ON)
option(SACCADE_BUILD_DEVICES "Build the devices: simulator (VTK), cameras, head controllers (libusb)" ON)
option(SACCADE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SACCADE_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(SACCADE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SACCADE_TSAN "Build with ThreadSanitizer" OFF)
option(SACCADE_FUZZ "Build the libFuzzer targets (tests/fuzz; clang) with ASan and UBSan" OFF)

# Real data for tests and evaluation (see ../shared/data/README.md). Never part of the repository.
set(_default_data "")
if(EXISTS "${CMAKE_SOURCE_DIR}/../shared/data")
  get_filename_component(_default_data "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()
set(SACCADE_DATA_DIR "${_default_data}" CACHE PATH
    "Directory with the real test data (ycb/, coil-100/, middlebury/, opencv-stereo-calib/); the environment variable SACCADE_DATA_DIR overrides it at run time")

if(SACCADE_BUILD_UI AND NOT SACCADE_BUILD_DEVICES)
  message(FATAL_ERROR "SACCADE_BUILD_UI needs SACCADE_BUILD_DEVICES (the GUI runs on the simulated or real head)")
endif()

include(cmake/SaccadeWarnings.cmake)

if(SACCADE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SACCADE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SACCADE_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SACCADE_TSAN)
  if(SACCADE_SANITIZE)
    message(FATAL_ERROR "SACCADE_TSAN and SACCADE_SANITIZE cannot be combined (ThreadSanitizer excludes AddressSanitizer)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()


find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

# Every executable (the program, tests) links this: in a TSan build it makes OpenCV's parallel
# loops serial and spdlog's registry before main() (tests/sanitizers/tsan_init.cpp); otherwise
# it is empty.
add_library(saccade_executable_init INTERFACE)
if(SACCADE_TSAN)
  add_library(saccade_tsan_init OBJECT tests/sanitizers/tsan_init.cpp)
  target_include_directories(saccade_tsan_init SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(saccade_tsan_init PRIVATE spdlog::spdlog)
  target_link_libraries(saccade_executable_init INTERFACE $<TARGET_OBJECTS:saccade_tsan_init> ${OpenCV_LIBS} spdlog::spdlog)
endif()

set(SACCADE_ASSETS_DIR "${CMAKE_SOURCE_DIR}/assets")

add_subdirectory(engine)
add_subdirectory(devices)
if(SACCADE_BUILD_DEVICES)
  add_subdirectory(experiment)
endif()
if(SACCADE_BUILD_UI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
add_subdirectory(packaging)

if(SACCADE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SACCADE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SACCADE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
