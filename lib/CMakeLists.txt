# latentslam::core: the SLAM core, flight I/O and configs. Plain C++ with Eigen, HDF5 and
# OpenCV; no libtorch, so it builds in seconds and is testable on its own.
add_library(latentslam_core SHARED
  latentslam/atomic_file.cc
  latentslam/config.cc
  latentslam/flight.cc
  latentslam/pose_cells.cc
  latentslam/experience_map.cc
  latentslam/odometry_filter.cc
  latentslam/template_view_cells.cc
  latentslam/frame_source.cc
  latentslam/visual_odometry.cc
  latentslam/latent_view_cells.cc
  latentslam/slam_runtime.cc
  latentslam/alignment.cc
  latentslam/action_motion_model.cc
  latentslam/map_output.cc
  latentslam/png_file.cc
  latentslam/map_file.cc
  latentslam/loop_closure_metrics.cc
  latentslam/run_evaluation.cc
  latentslam/place_recognition.cc
)
add_library(latentslam::core ALIAS latentslam_core)
set_target_properties(latentslam_core PROPERTIES EXPORT_NAME core OUTPUT_NAME latentslam_core
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(latentslam_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(latentslam_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES} spdlog::spdlog Threads::Threads)
lslam_warnings(latentslam_core)

install(TARGETS latentslam_core EXPORT latentslamTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY latentslam DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
target_include_directories(latentslam_core SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(latentslam_core PRIVATE ${HDF5_DEFINITIONS})
