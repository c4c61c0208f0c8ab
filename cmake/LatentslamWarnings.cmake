# Warnings for the project's own code. Dependencies come in as imported targets, whose include
# directories CMake marks SYSTEM, so their headers do not trip these.
# CI builds with -DLSLAM_WERROR=ON (tools/test.sh); users get warnings, not errors.
option(LSLAM_WERROR "Treat warnings in the project's own code as errors" OFF)
function(lslam_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion -Wnon-virtual-dtor -Woverloaded-virtual)
  if(LSLAM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
