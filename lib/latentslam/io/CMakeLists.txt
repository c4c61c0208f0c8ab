lslam_layer(io
  capture_source.cc
  euroc_dataset.cc
  event_file.cc
  flight.cc
  flight_import.cc
  flight_probe.cc
  flight_source.cc
  frame_log.cc
  image_folder_source.cc
  map_file.cc
  map_output.cc
  map_viewer.cc
  model_metadata.cc
  odometry_csv.cc
  px4_log.cc
  rosbag_file.cc
  run_manifest.cc
  timed_tracks.cc
  source_support.cc
  trajectory_export.cc
  trajectory_file.cc
  tum_rgbd_dataset.cc
  ulog.cc
)
target_link_libraries(latentslam_io
  PUBLIC latentslam_slam latentslam_util
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_videoio ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES} spdlog::spdlog
          bz2 lz4  # ROS bag chunks (libbz2-dev, liblz4-dev)
          jpeg png  # image folders, decoded with their checks (libjpeg-dev, libpng-dev: OpenCV's own)
          Threads::Threads)
target_include_directories(latentslam_io SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(latentslam_io PRIVATE ${HDF5_DEFINITIONS})
# The viewer's page (map_viewer.html) compiled in as a string: regenerated when the page changes.
file(READ map_viewer.html LSLAM_MAP_VIEWER_PAGE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS map_viewer.html)
configure_file(map_viewer_page.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/latentslam/io/map_viewer_page.h @ONLY)
target_include_directories(latentslam_io PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
