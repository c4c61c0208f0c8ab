# latentslam::train: the generative model, free-energy training and TorchScript export.
add_library(latentslam_train SHARED
  latentslam/train/calibration.cc
  latentslam/train/checkpoint.cc
  latentslam/train/compute_format.cc
  latentslam/train/distributed.cc
  latentslam/train/export.cc
  latentslam/train/initial_weights.cc
  latentslam/train/frame_store.cc
  latentslam/train/free_energy.cc
  latentslam/train/networks.cc
  latentslam/train/place_loss.cc
  latentslam/train/sequence_data.cc
  latentslam/train/train_config.cc
  latentslam/train/trainer.cc
  latentslam/train/training_plots.cc
)
add_library(latentslam::train ALIAS latentslam_train)
set_target_properties(latentslam_train PROPERTIES EXPORT_NAME train
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                      INSTALL_RPATH "$ORIGIN")
target_include_directories(latentslam_train PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(latentslam_train PUBLIC latentslam_core latentslam_eval latentslam_infer ${TORCH_LIBRARIES}
                      PRIVATE spdlog::spdlog opencv_imgproc opencv_imgcodecs)
# c10d's Gloo process group (ProcessGroupGloo.hpp is compiled only with USE_C10D_GLOO; its
# symbols are in libtorch_cpu, Gloo's headers in libgloo-dev).
target_compile_definitions(latentslam_train PRIVATE USE_C10D_GLOO)
lslam_warnings(latentslam_train)
# <torch/torch.h> costs ~25 s per translation unit here; compile it once.
target_precompile_headers(latentslam_train PRIVATE <torch/torch.h>)

install(TARGETS latentslam_train EXPORT latentslamTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY latentslam DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
