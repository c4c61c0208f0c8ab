lslam_layer(io
  event_file.cc
  flight.cc
  flight_trial_read.cc
  frame_log.cc
  map_figure.cc
  map_file.cc
  map_output.cc
  map_viewer.cc
  model_metadata.cc
  run_manifest.cc
  trajectory_export.cc
  trajectory_file.cc
)
target_link_libraries(latentslam_io
  PUBLIC latentslam_slam latentslam_util
  PRIVATE opencv_imgproc opencv_imgcodecs ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES} spdlog::spdlog Threads::Threads)
target_include_directories(latentslam_io SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(latentslam_io PRIVATE ${HDF5_DEFINITIONS})
# The viewer's page (map_viewer.html) compiled in as a string: regenerated when the page changes.
file(READ map_viewer.html LSLAM_MAP_VIEWER_PAGE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS map_viewer.html)
configure_file(map_viewer_page.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/latentslam/io/map_viewer_page.h @ONLY)
target_include_directories(latentslam_io PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
