add_executable(saccade_bench_peripheral bench_peripheral.cpp)
target_link_libraries(saccade_bench_peripheral PRIVATE saccade_engine benchmark::benchmark)
saccade_warnings(saccade_bench_peripheral)

if(SACCADE_BUILD_DEVICES)
  add_executable(saccade_bench_render bench_render.cpp)
  target_link_libraries(saccade_bench_render PRIVATE saccade_sim benchmark::benchmark)
  saccade_warnings(saccade_bench_render)
endif()
