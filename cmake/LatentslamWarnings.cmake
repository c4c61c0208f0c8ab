# Warnings for the project's own code. Dependencies come in as imported targets, whose include
# directories CMake marks SYSTEM, so their headers do not trip these.
function(lslam_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion -Wnon-virtual-dtor -Woverloaded-virtual)
endfunction()
