include(GoogleTest)
find_package(GTest REQUIRED)

add_library(lslam_test_fixtures STATIC flight_fixtures.cc)
target_link_libraries(lslam_test_fixtures PUBLIC latentslam_core ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(lslam_test_fixtures SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})

# One test binary per concept, named after the header it tests.
function(lslam_test name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE lslam_test_fixtures GTest::gtest_main ${ARGN})
  target_compile_definitions(${name} PRIVATE LSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LSLAM_APP_DIR="$<TARGET_FILE_DIR:lslam-run>")
  lslam_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

lslam_test(flight_test)
lslam_test(motion_test)
lslam_test(pose_cells_test)
lslam_test(experience_map_test)
lslam_test(odometry_filter_test)
lslam_test(template_view_cells_test)
lslam_test(config_test latentslam_train)
lslam_test(configs_test latentslam_train latentslam_synth)
lslam_test(torch_threads_test latentslam_infer)
lslam_test(apps_test nlohmann_json::nlohmann_json)
foreach(t box_bvh_test scene_test renderer_test flight_model_test odometry_model_test synth_config_test)
  lslam_test(${t} latentslam_synth)
endforeach()
# The libtorch tests share one precompiled <torch/torch.h>, built with their flags (-fPIE) and
# with no definitions they lack.
add_library(lslam_test_torch_pch OBJECT torch_pch.cc)
target_link_libraries(lslam_test_torch_pch PRIVATE ${TORCH_LIBRARIES})
set_target_properties(lslam_test_torch_pch PROPERTIES POSITION_INDEPENDENT_CODE OFF)
target_compile_options(lslam_test_torch_pch PRIVATE -fPIE)
lslam_warnings(lslam_test_torch_pch)
target_precompile_headers(lslam_test_torch_pch PRIVATE <torch/torch.h>)
foreach(t free_energy_test sequence_data_test export_test trainer_test)
  lslam_test(${t} latentslam_train)
  target_precompile_headers(${t} REUSE_FROM lslam_test_torch_pch)
endforeach()
add_dependencies(trainer_test lslam-train lslam-synth)
add_dependencies(apps_test lslam-train lslam-run lslam-synth lslam-eval)

add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)
