# Offline evaluation against ground truth (like Cartographer's ground_truth/).
lslam_layer(eval
  loop_closure_metrics.cc
  map_evaluation.cc
  place_recognition.cc
  report.cc
  view_cell_calibration.cc
)
target_link_libraries(latentslam_eval PUBLIC latentslam_io latentslam_slam latentslam_util
                      PRIVATE opencv_imgproc)
