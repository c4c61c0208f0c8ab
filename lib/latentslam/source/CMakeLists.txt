lslam_layer(source
  capture_source.cc
  flight_source.cc
  frame_buffer.cc
  frame_rate.cc
  image_folder_source.cc
  odometry_csv.cc
)
target_link_libraries(latentslam_source
  PUBLIC latentslam_io latentslam_slam latentslam_util
  PRIVATE opencv_imgproc opencv_videoio spdlog::spdlog
          jpeg png)  # image folders, decoded with their checks (libjpeg-dev, libpng-dev: OpenCV's own)
