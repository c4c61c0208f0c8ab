# Recordings of other tools into flights (lslam-import): not part of the onboard runtime
# (latentslam::core), so an onboard build carries neither these readers nor libbz2 / liblz4.
lslam_layer(import
  euroc_dataset.cc
  flight_import.cc
  px4_log.cc
  rosbag_file.cc
  timed_tracks.cc
  tum_rgbd_dataset.cc
  ulog.cc
)
target_link_libraries(latentslam_import
  PUBLIC latentslam_io latentslam_util
  PRIVATE spdlog::spdlog
          bz2 lz4)  # ROS bag chunks (libbz2-dev, liblz4-dev)
