# libFuzzer targets for the readers of untrusted input (docs/robustness.md). Built only by a
# -DLSLAM_FUZZ=ON configure with clang (tools/fuzz.sh), never by the main build.
foreach(target flight_reader config map_reader odometry_csv model_metadata ulog rosbag)
  add_executable(${target}_fuzz ${target}_fuzz.cc)
  target_link_libraries(${target}_fuzz PRIVATE latentslam_io latentslam_source latentslam_import latentslam_eval latentslam_synth)
  target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
