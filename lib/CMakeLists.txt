# The libraries under lib/, one CMake target per layer (docs/architecture.md). None uses libtorch.
#   latentslam::util   configs, errors, atomic files, PNG files, plots, similarity alignment
#   latentslam::slam   the onboard core: view cells, pose cells, experience map, odometry, runtime
#   latentslam::io     the project's own file formats (flight, map, run outputs, models' metadata)
#   latentslam::source frame sources: flights, video and cameras, image folders with odometry CSV
#   latentslam::import other tools' recordings (PX4 ULog, ROS bags, EuRoC, TUM RGB-D) into flights
#   latentslam::eval   offline evaluation against ground truth and its reports
#   latentslam_synth   the synthetic lab behind lslam-synth (not installed)
#   latentslam::core   util + slam + io + source: the onboard runtime, without evaluation or import

# A shared, installed, exported library of one layer: lslam_layer(NAME SOURCES...).
function(lslam_layer name)
  add_library(latentslam_${name} SHARED ${ARGN})
  add_library(latentslam::${name} ALIAS latentslam_${name})
  set_target_properties(latentslam_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME latentslam_${name}
                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                        INSTALL_RPATH "$ORIGIN")
  target_include_directories(latentslam_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/lib>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  lslam_warnings(latentslam_${name})
  install(TARGETS latentslam_${name} EXPORT latentslamTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

add_subdirectory(latentslam/util)
add_subdirectory(latentslam/slam)
add_subdirectory(latentslam/io)
add_subdirectory(latentslam/source)
add_subdirectory(latentslam/import)
add_subdirectory(latentslam/eval)
add_subdirectory(latentslam/synth)

add_library(latentslam_core INTERFACE)
add_library(latentslam::core ALIAS latentslam_core)
set_target_properties(latentslam_core PROPERTIES EXPORT_NAME core)
target_link_libraries(latentslam_core INTERFACE latentslam_util latentslam_slam latentslam_io latentslam_source)
install(TARGETS latentslam_core EXPORT latentslamTargets)

install(DIRECTORY latentslam DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h"
        PATTERN synth EXCLUDE)
