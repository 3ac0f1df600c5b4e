# Warnings as errors for the project's own code; third-party headers come in as SYSTEM includes
# through their imported targets and are not affected. GCC is the compiler of the builds; clang
# builds the fuzzers (its -Wshadow family differs from GCC's -Wshadow=local).
function(saccade_warnings target)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor -Werror)
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wnon-virtual-dtor -Werror)
  endif()
endfunction()
