# The onboard core: no file I/O, no plotting.
lslam_layer(slam
  action_motion_model.cc
  block_cholesky.cc
  cell_index.cc
  closure_gate.cc
  dead_reckoning.cc
  experience_map.cc
  frame_loop.cc
  graph_window.cc
  latent_view_cells.cc
  map_track.cc
  odometry_filter.cc
  pose_cell_position.cc
  pose_cells.cc
  pose_graph.cc
  robust_pose_graph.cc
  slam_runtime.cc
  stamp_sync.cc
  template_view_cells.cc
  visual_odometry.cc
)
target_link_libraries(latentslam_slam PUBLIC latentslam_util PRIVATE opencv_imgproc Ceres::ceres)
target_include_directories(latentslam_slam SYSTEM PRIVATE ${HNSWLIB_INCLUDE_DIR})
# hnswlib 0.6.2's SSE prefetches read one link past a list's end (a harmless prefetch address,
# hnswlib issues #107 and #578), which ASan reports; its own sanitizer builds turn them off too.
if(LSLAM_SANITIZE MATCHES "address")
  set_source_files_properties(cell_index.cc PROPERTIES COMPILE_DEFINITIONS NO_MANUAL_VECTORIZATION)
endif()
