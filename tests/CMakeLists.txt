include(GoogleTest)

# A GoogleTest executable whose tests ctest runs one process each; the tests of a suite named in
# SHARED run in one process together (they share an expensive SetUpTestSuite), as one ctest test
# named SUITE.all.
# COST: seconds one of its tests takes, about (ctest starts the costlier tests first, which keeps
# both cores busy to the end of a fresh clone's first run, when it has no timings of its own yet).
function(saccade_test name)
  cmake_parse_arguments(T "" "COST" "SOURCES;LIBS;LABELS;SHARED" ${ARGN})
  if(NOT T_COST)
    set(T_COST 0)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main saccade_executable_init)
  saccade_warnings(${name})
  set(_filter "*")
  if(T_SHARED)
    foreach(suite ${T_SHARED})
      add_test(NAME ${suite}.all COMMAND ${name} --gtest_filter=${suite}.*)
      set_tests_properties(${suite}.all PROPERTIES LABELS "${T_LABELS}" SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
                                                   COST 60)
    endforeach()
    list(TRANSFORM T_SHARED APPEND ".*" OUTPUT_VARIABLE _shared)
    list(JOIN _shared ":" _shared)
    set(_filter "*-${_shared}")  # every test but those suites'
  endif()
  # One label: gtest_discover_tests (CMake 3.25) passes only the first element of a list on.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 TEST_FILTER "${_filter}"
                       PROPERTIES COST ${T_COST} LABELS "${T_LABELS}")
endfunction()

saccade_test(saccade_engine_tests
  SOURCES engine/camera_test.cpp engine/calibration_io_test.cpp engine/head_model_test.cpp
          engine/stereo_middlebury_test.cpp engine/features_test.cpp engine/image_tracking_test.cpp engine/stereo_calibrator_test.cpp
          engine/hypotheses_test.cpp engine/gaze_test.cpp
          engine/look_test.cpp engine/validation_test.cpp engine/accumulation_test.cpp
          engine/learning_test.cpp engine/recording_test.cpp engine/recognition_coil_test.cpp
          engine/recognition_test.cpp engine/store_test.cpp
          engine/learned_views_test.cpp engine/change_test.cpp engine/controller_test.cpp
          engine/data_dir_test.cpp engine/session_stages_test.cpp engine/parallel_test.cpp
  LIBS saccade_engine saccade_camera LABELS engine
  # The features and vocabulary of 3,600 COIL-100 photographs, computed once for both evaluations.
  SHARED CoilRecognition)

# docs/architecture.md, Rules, 1: the engine includes and links no GLFW, ImGui, VTK or libusb.
add_test(NAME layering.engine_has_no_ui_or_device_dependencies
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DBINARY_DIR=${CMAKE_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
set_tests_properties(layering.engine_has_no_ui_or_device_dependencies PROPERTIES LABELS engine)

add_test(NAME cli.calibrate_and_stereo COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli_engine_test.sh
                                               $<TARGET_FILE:saccade> "${SACCADE_DATA_DIR}")
# Without the real data they end with 77 (tests/app/cli_common.sh): skipped, not passed.
set_tests_properties(cli.calibrate_and_stereo PROPERTIES LABELS app SKIP_RETURN_CODE 77)
add_test(NAME cli.db COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli_db_test.sh $<TARGET_FILE:saccade> "${SACCADE_DATA_DIR}")
set_tests_properties(cli.db PROPERTIES LABELS app SKIP_RETURN_CODE 77)

# The TSan build (SACCADE_TSAN) defines only the tests of the code that runs on more than one
# thread: the engine's (the controller's worker, the session's two-eye perception), the real
# devices' (the cameras' readers) and the window's (the UI thread over the controller); it runs
# them without the command-line tests (label app). The simulator's tests and the command-line
# tests are single-threaded and run in the release and ASan builds.
if(SACCADE_BUILD_DEVICES)
  saccade_test(saccade_real_device_tests
    SOURCES devices/maestro_test.cpp devices/capture_test.cpp devices/device_file_test.cpp
    LIBS saccade_real LABELS devices)
  target_compile_definitions(saccade_real_device_tests PRIVATE
                             SACCADE_UDEV_RULES="${CMAKE_SOURCE_DIR}/packaging/udev/70-saccade.rules")
endif()

if(SACCADE_BUILD_DEVICES AND NOT SACCADE_TSAN)
  saccade_test(saccade_experiment_tests SOURCES experiment/experiment_test.cpp LIBS saccade_experiment LABELS experiment)
  saccade_test(saccade_sim_tests
    SOURCES devices/mesh_test.cpp devices/scene_test.cpp devices/teacher_test.cpp devices/hand_test.cpp
            devices/sim_head_test.cpp
    LIBS saccade_sim_core LABELS devices)
  saccade_test(saccade_render_tests
    SOURCES devices/renderer_test.cpp devices/perception_sim_test.cpp devices/gaze_sim_test.cpp
            devices/validation_sim_test.cpp devices/learning_sim_test.cpp
            devices/recognition_sim_test.cpp devices/show_sim_test.cpp
            devices/parallax_sim_test.cpp devices/moved_segment_sim_test.cpp
    LIBS saccade_sim saccade_camera LABELS display COST 30)
  # Long: 500 steps on the simulator (about 3 minutes); not in the sanitizer builds.
  if(NOT SACCADE_SANITIZE)
    saccade_test(saccade_soak_test SOURCES devices/soak_test.cpp LIBS saccade_sim LABELS "display;soak" COST 140)
  endif()
  # scripts/fetch-data.sh against a mirror of built-in objects on 127.0.0.1 (tests/data/).
  add_executable(saccade_test_object data/test_object.cpp)
  target_link_libraries(saccade_test_object PRIVATE saccade_sim_core saccade_executable_init)
  saccade_warnings(saccade_test_object)
  add_test(NAME data.fetch_from_a_mirror COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/data/fetch_data_test.sh
                                                 ${CMAKE_SOURCE_DIR} $<TARGET_FILE:saccade_test_object>)
  set_tests_properties(data.fetch_from_a_mirror PROPERTIES LABELS app)
  add_test(NAME cli.render_and_move COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli_test.sh $<TARGET_FILE:saccade>
                                            ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.render_and_move PROPERTIES LABELS display COST 70)
  # Under the sanitizers one seed runs (four runs there take three minutes); the release build
  # checks the aggregate, the paper's method and determinism.
  if(SACCADE_SANITIZE OR SACCADE_TSAN)
    set(experiment_runs once)
  else()
    set(experiment_runs all)
  endif()
  add_test(NAME cli.experiment COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli_experiment_test.sh
                                       $<TARGET_FILE:saccade> "${SACCADE_DATA_DIR}" ${experiment_runs})
  set_tests_properties(cli.experiment PROPERTIES LABELS display COST 70 SKIP_RETURN_CODE 77)
endif()

if(SACCADE_BUILD_UI)
  # The window's logic that needs no window.
  saccade_test(saccade_ui_tests SOURCES ui/frame_pacer_test.cpp LABELS ui)
  target_include_directories(saccade_ui_tests PRIVATE ${CMAKE_SOURCE_DIR})
  # The window driven by real X input events (xdotool), each test on its own Xvfb.
  add_test(NAME gui.learn_name_and_recognise
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ui/gui_learn_test.sh $<TARGET_FILE:saccade>
                   ${CMAKE_CURRENT_BINARY_DIR}/gui_learn)
  add_test(NAME gui.malformed_input
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ui/gui_faults_test.sh $<TARGET_FILE:saccade> ${CMAKE_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/gui_faults)
  add_test(NAME gui.replay_a_recording
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ui/gui_replay_test.sh $<TARGET_FILE:saccade> ${CMAKE_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/gui_replay)
  # The frame budget while dragging (median, ms) holds for the release build's drawing only.
  if(SACCADE_SANITIZE OR SACCADE_TSAN)
    set(drag_frame_budget 0)
  else()
    set(drag_frame_budget 20)
  endif()
  add_test(NAME gui.teacher_moves_by_hand
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ui/gui_hand_test.sh $<TARGET_FILE:saccade> ${CMAKE_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/gui_hand ${drag_frame_budget})
  set_tests_properties(gui.learn_name_and_recognise gui.malformed_input gui.replay_a_recording
                       gui.teacher_moves_by_hand PROPERTIES LABELS display RUN_SERIAL TRUE)
endif()

# The Debian package (packaging/CMakeLists.txt): built by CPack, unpacked and run; then installed
# with apt on a clean Debian 12 made by debootstrap. Not in sanitizer builds: their binary needs
# the sanitizer runtimes, which a package does not declare.
if(SACCADE_BUILD_UI AND NOT SACCADE_SANITIZE AND NOT SACCADE_TSAN)
  set(_deb ${CMAKE_CURRENT_BINARY_DIR}/package/pkg/saccade_${PROJECT_VERSION}_amd64.deb)
  add_test(NAME package.deb_unpacked
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/packaging/deb_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_VERSION}
                   ${CMAKE_CURRENT_BINARY_DIR}/package)
  add_test(NAME package.clean_debian_install
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/packaging/clean_install_test.sh ${_deb}
                   ${CMAKE_CURRENT_BINARY_DIR}/package_install)
  set_tests_properties(package.deb_unpacked PROPERTIES LABELS package FIXTURES_SETUP deb COST 200)
  set_tests_properties(package.clean_debian_install PROPERTIES LABELS package FIXTURES_REQUIRED deb
                       SKIP_RETURN_CODE 77 TIMEOUT 900 COST 180)
endif()

# The README's length, the documentation's links, and no development history in the repository.
add_test(NAME docs.readme_links_and_history COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py ${CMAKE_SOURCE_DIR})

find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  add_test(NAME format.clang_format
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DCLANG_FORMAT=${CLANG_FORMAT}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
endif()
