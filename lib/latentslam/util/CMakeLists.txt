lslam_layer(util
  alignment.cc
  atomic_file.cc
  checksum.cc
  config.cc
  plot.cc
  png_file.cc
  progress.cc
  stop_signal.cc
  text.cc
)
target_link_libraries(latentslam_util
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs spdlog::spdlog)
