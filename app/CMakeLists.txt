add_executable(saccade main.cpp engine_commands.cpp learn_command.cpp db_commands.cpp)
target_link_libraries(saccade PRIVATE saccade_engine saccade_camera CLI11::CLI11 nlohmann_json::nlohmann_json)
if(SACCADE_BUILD_DEVICES)
  target_sources(saccade PRIVATE sim_commands.cpp experiment_command.cpp)
  target_link_libraries(saccade PRIVATE saccade_sim)
  target_compile_definitions(saccade PRIVATE SACCADE_HAVE_SIM=1)
endif()
saccade_warnings(saccade)
# GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s <regex> when the sanitizers are on (a
# false positive in std::function's move); db_commands.cpp uses std::regex for --pattern.
set_source_files_properties(db_commands.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
