# latentslam_synth: the synthetic warehouse, its renderer, the drone and odometry models, and the
# flight generator behind lslam-synth. No libtorch.
add_library(latentslam_synth STATIC
  latentslam/synth/box_bvh.cc
  latentslam/synth/flight_generator.cc
  latentslam/synth/flight_model.cc
  latentslam/synth/odometry_model.cc
  latentslam/synth/preview.cc
  latentslam/synth/renderer.cc
  latentslam/synth/scene.cc
  latentslam/synth/synth_config.cc
)
target_include_directories(latentslam_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(latentslam_synth PUBLIC latentslam_core PRIVATE opencv_imgproc opencv_imgcodecs)
target_compile_definitions(latentslam_synth PRIVATE
  LSLAM_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/configs")
lslam_warnings(latentslam_synth)
