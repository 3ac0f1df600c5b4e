# Fails when a C++ file of the project is not formatted by .clang-format.
#   cmake -DSOURCE_DIR=... -DCLANG_FORMAT=... -P check_format.cmake
set(files "")
foreach(dir engine devices experiment app ui tests bench)
  file(GLOB_RECURSE found "${SOURCE_DIR}/${dir}/*.h" "${SOURCE_DIR}/${dir}/*.cpp")
  list(APPEND files ${found})
endforeach()
execute_process(COMMAND "${CLANG_FORMAT}" --dry-run -Werror ${files}
                WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE result ERROR_VARIABLE errors)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "not formatted (run clang-format -i on these):\n${errors}")
endif()
list(LENGTH files n)
message(STATUS "${n} files formatted")
