# Thin mains: parsing and wiring only.
add_library(lslam_app STATIC app.cc)
target_link_libraries(lslam_app PUBLIC CLI11::CLI11 spdlog::spdlog latentslam_core)
lslam_warnings(lslam_app)

foreach(name train run synth eval)
  add_executable(lslam-${name} lslam_${name}.cc)
  target_link_libraries(lslam-${name} PRIVATE lslam_app)
  lslam_warnings(lslam-${name})
endforeach()
target_link_libraries(lslam-train PRIVATE latentslam_train latentslam_infer)
target_link_libraries(lslam-run PRIVATE latentslam_infer)
target_link_libraries(lslam-synth PRIVATE latentslam_synth)
target_link_libraries(lslam-eval PRIVATE latentslam_eval)
set_target_properties(lslam-train lslam-run lslam-synth lslam-eval PROPERTIES
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS lslam-train lslam-run lslam-synth lslam-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
