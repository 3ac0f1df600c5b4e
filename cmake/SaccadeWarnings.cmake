# Warnings as errors for the project's own code; third-party headers come in as SYSTEM includes
# through their imported targets and are not affected.
function(saccade_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor
                                           -Werror)
endfunction()
