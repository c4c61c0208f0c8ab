# The synthetic warehouse, its renderer, the drone and odometry models, and the flight generator
# behind lslam-synth. Not installed.
add_library(latentslam_synth STATIC
  box_bvh.cc
  camera_effects.cc
  flight_generator.cc
  flight_model.cc
  odometry_model.cc
  preview.cc
  renderer.cc
  scene.cc
  synth_config.cc
)
target_include_directories(latentslam_synth PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(latentslam_synth PUBLIC latentslam_io latentslam_util PRIVATE opencv_imgproc opencv_imgcodecs)
target_compile_definitions(latentslam_synth PRIVATE LSLAM_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
lslam_warnings(latentslam_synth)
