include(GoogleTest)
find_package(GTest REQUIRED)

add_library(lslam_test_fixtures STATIC flight_fixtures.cc)
target_link_libraries(lslam_test_fixtures PUBLIC latentslam_core latentslam_import latentslam_eval ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(lslam_test_fixtures SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(lslam_test_fixtures PRIVATE LSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A real tiny lab flight, rendered in-process (tests of the runtime and its outputs).
add_library(lslam_lab_fixture STATIC lab_fixture.cc)
target_link_libraries(lslam_lab_fixture PUBLIC lslam_test_fixtures latentslam_synth)

# One test binary per concept, named after the header it tests.
# Labels: `ctest -L unit` runs the fast half; `end-to-end` tests run the apps (and roscore,
# Chromium, the installed package) as a user would.
set(LSLAM_END_TO_END_TESTS apps_test run_test safe_stop_test calibrate_app_test map_evaluation_test full_disk_test
    trainer_test distributed_test ros_node_test bag_recording_test)
function(lslam_test name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE lslam_test_fixtures GTest::gtest_main ${ARGN})
  target_compile_definitions(${name} PRIVATE LSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LSLAM_APP_DIR="$<TARGET_FILE_DIR:lslam-run>")
  lslam_warnings(${name})
  set(label unit)
  if(name IN_LIST LSLAM_END_TO_END_TESTS)
    set(label end-to-end)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
endfunction()

lslam_test(flight_test)
add_dependencies(flight_test lslam-run)
lslam_test(motion_test)
lslam_test(pose_cells_test)
lslam_test(experience_map_test)
lslam_test(graph_window_test)
lslam_test(map_track_test)
lslam_test(block_cholesky_test)
lslam_test(pose_graph_test)
lslam_test(robust_pose_graph_test)
lslam_test(closure_gate_test)
lslam_test(odometry_filter_test)
lslam_test(template_view_cells_test)
lslam_test(cell_index_test)
lslam_test(flight_source_test)
lslam_test(capture_source_test opencv_imgcodecs opencv_imgproc opencv_videoio)
lslam_test(image_folder_source_test opencv_imgcodecs opencv_imgproc)
lslam_test(odometry_csv_test)
lslam_test(ulog_test)
lslam_test(px4_log_test)
add_dependencies(px4_log_test lslam-import lslam-run)
lslam_test(flight_import_test)
add_dependencies(flight_import_test lslam-import lslam-run)
foreach(t euroc_dataset_test tum_rgbd_dataset_test)
  lslam_test(${t} opencv_imgcodecs spdlog::spdlog)
  add_dependencies(${t} lslam-import lslam-run)
endforeach()
lslam_test(frame_rate_test)
lslam_test(frame_buffer_test)
lslam_test(text_test)
lslam_test(atomic_file_test)
lslam_test(utf8_test)
lslam_test(progress_test spdlog::spdlog)
lslam_test(png_file_test opencv_imgcodecs)
lslam_test(event_file_test opencv_imgcodecs)
lslam_test(map_file_test)
lslam_test(map_viewer_test opencv_imgcodecs)
lslam_test(map_figure_test opencv_imgcodecs)
lslam_test(frame_log_test)
lslam_test(stamp_sync_test)
lslam_test(trajectory_file_test)
lslam_test(dead_reckoning_test)
foreach(t slam_runtime_test frame_loop_test map_output_test)
  lslam_test(${t} lslam_lab_fixture opencv_imgcodecs)
endforeach()
lslam_test(visual_odometry_test opencv_imgproc)
lslam_test(latent_view_cells_test)
lslam_test(alignment_test)
lslam_test(plot_test opencv_imgcodecs)
lslam_test(action_motion_model_test)
lslam_test(loop_closure_metrics_test)
lslam_test(view_cell_calibration_test latentslam_eval)
lslam_test(calibrate_app_test lslam_lab_fixture nlohmann_json::nlohmann_json)
add_dependencies(calibrate_app_test lslam-train lslam-run)
lslam_test(place_recognition_test)
lslam_test(config_test latentslam_train)
lslam_test(train_config_test latentslam_train)
lslam_test(model_metadata_test)
lslam_test(configs_test latentslam_train latentslam_synth)
lslam_test(torch_threads_test latentslam_infer)
lslam_test(apps_test nlohmann_json::nlohmann_json)
foreach(t preview_test box_bvh_test scene_test renderer_test flight_model_test odometry_model_test synth_config_test camera_effects_test
          flight_generator_test)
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
foreach(t training_plots_test free_energy_test sequence_data_test place_loss_test export_test trainer_test posterior_filter_test
          native_step_check_test checkpoint_test networks_test distributed_test compute_format_test)
  lslam_test(${t} latentslam_train)
  target_precompile_headers(${t} REUSE_FROM lslam_test_torch_pch)
endforeach()
add_dependencies(trainer_test lslam-train lslam-synth)
add_dependencies(posterior_filter_test lslam-run)
lslam_test(run_test nlohmann_json::nlohmann_json)
lslam_test(map_evaluation_test)
add_dependencies(map_evaluation_test lslam-run lslam-synth lslam-eval)
add_dependencies(run_test lslam-run lslam-synth)
lslam_test(safe_stop_test lslam_lab_fixture nlohmann_json::nlohmann_json)
add_dependencies(safe_stop_test lslam-run)
add_dependencies(apps_test lslam-train lslam-run lslam-synth lslam-eval)
lslam_test(full_disk_test)
add_dependencies(full_disk_test lslam-train lslam-run lslam-synth)

add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DPYTHON=${Python3_EXECUTABLE} -DSANITIZE=${LSLAM_SANITIZE}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600 LABELS end-to-end)
target_link_libraries(training_plots_test PRIVATE opencv_imgcodecs)
target_link_libraries(preview_test PRIVATE opencv_imgcodecs)

# The Python module against the real apps (python/, docs/python.md), with Debian's pytest.
if(LSLAM_HAVE_PYTHON)
  add_test(NAME python_bindings
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_bindings.py)
  set_tests_properties(python_bindings PROPERTIES TIMEOUT 600 LABELS end-to-end
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;LSLAM_APP_DIR=${PROJECT_BINARY_DIR}/apps")
  add_dependencies(apps_test latentslam_python)  # built with the suite
endif()

# docs/architecture.md lists every public header (issue 28: a doc a test keeps true).
find_package(Python3 COMPONENTS Interpreter)
add_test(NAME architecture_doc COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/check_architecture_doc.py
                                       ${PROJECT_SOURCE_DIR})
set_tests_properties(architecture_doc PROPERTIES LABELS unit)
# No function of the project's own over 80 lines (issue 28).
add_test(NAME function_length COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/check_function_length.py
                                      ${PROJECT_SOURCE_DIR})
set_tests_properties(function_length PROPERTIES LABELS unit)

# The shell scripts pass shellcheck (Debian shellcheck; tools/install-deps.sh installs it).
find_program(SHELLCHECK shellcheck)
if(SHELLCHECK)
  file(GLOB scripts ${PROJECT_SOURCE_DIR}/tools/*.sh ${PROJECT_SOURCE_DIR}/tools/*/*.sh)
  add_test(NAME shellcheck COMMAND ${SHELLCHECK} -f gcc ${scripts} ${PROJECT_SOURCE_DIR}/.ci/run
                                   ${PROJECT_SOURCE_DIR}/tools/lslam-torchrun)
  set_tests_properties(shellcheck PROPERTIES LABELS unit)
endif()

# map.html in Debian's headless Chromium (skipped without it), driven from Debian's pytest.
if(Python3_Interpreter_FOUND)
  add_test(NAME map_viewer_browser
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_map_viewer.py)
  set_tests_properties(map_viewer_browser PROPERTIES TIMEOUT 300 LABELS end-to-end ENVIRONMENT "LSLAM_APP_DIR=${PROJECT_BINARY_DIR}/apps"
                       SKIP_REGULAR_EXPRESSION "[0-9]+ skipped")
endif()

# The ROS 1 node against a real roscore and a real bag (where ROS is installed).
if(LSLAM_HAVE_ROS)
  lslam_test(ros_conversions_test latentslam_ros opencv_imgcodecs)
  lslam_test(frame_intake_test latentslam_ros)
  lslam_test(slam_node_test latentslam_ros lslam_lab_fixture)
  lslam_test(ros_node_test lslam_lab_fixture latentslam_ros nlohmann_json::nlohmann_json)
  add_dependencies(ros_node_test lslam-ros lslam-run)
  lslam_test(bag_recording_test latentslam_ros_bag opencv_imgcodecs opencv_imgproc spdlog::spdlog)
  add_dependencies(bag_recording_test lslam-import lslam-synth)
endif()
