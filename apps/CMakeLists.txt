# Thin mains: parsing and wiring only.
add_library(lslam_app STATIC app.cc)
target_link_libraries(lslam_app PUBLIC CLI11::CLI11 spdlog::spdlog latentslam_core)
lslam_warnings(lslam_app)

foreach(name train run synth eval import)
  add_executable(lslam-${name} lslam_${name}.cc)
  target_link_libraries(lslam-${name} PRIVATE lslam_app)
  lslam_warnings(lslam-${name})
endforeach()
target_link_libraries(lslam-train PRIVATE latentslam_train latentslam_infer)
# The mapping set-up lslam-run, lslam-ros and the Python module share (mapper.h, view_cells_setup.h).
add_library(lslam_mapper STATIC mapper.cc view_cells_setup.cc)
target_link_libraries(lslam_mapper PUBLIC lslam_app latentslam_infer)
target_include_directories(lslam_mapper PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})  # also for python/
lslam_warnings(lslam_mapper)
target_link_libraries(lslam-run PRIVATE lslam_mapper)
target_link_libraries(lslam-synth PRIVATE latentslam_synth)
target_link_libraries(lslam-eval PRIVATE latentslam_eval)
target_link_libraries(lslam-import PRIVATE latentslam_import)
set_target_properties(lslam-train lslam-run lslam-synth lslam-eval lslam-import PROPERTIES
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS lslam-train lslam-run lslam-synth lslam-eval lslam-import RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# torchrun with the flags Debian's torchrun needs (docs/training.md, "Distributed").
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/lslam-torchrun DESTINATION ${CMAKE_INSTALL_BINDIR})

# The ROS 1 node, where Debian's ROS packages are installed (ros/CMakeLists.txt).
if(LSLAM_HAVE_ROS)
  target_link_libraries(lslam-import PRIVATE latentslam_ros_bag)  # lslam-import bag
  target_compile_definitions(lslam-import PRIVATE LSLAM_HAVE_ROS)
  add_executable(lslam-ros lslam_ros.cc)
  target_link_libraries(lslam-ros PRIVATE lslam_mapper latentslam_ros)
  lslam_warnings(lslam-ros)
  set_target_properties(lslam-ros PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS lslam-ros RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # A ROS package beside the configs, so that roslaunch finds the node and its launch file
  # (ROS_PACKAGE_PATH=<prefix>/share; docs/ros.md): roslaunch looks for a node's executable inside
  # its package folder, hence the link there.
  install(FILES ${PROJECT_SOURCE_DIR}/ros/package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/latentslam)
  install(FILES ${PROJECT_SOURCE_DIR}/ros/launch/lslam.launch DESTINATION ${CMAKE_INSTALL_DATADIR}/latentslam/launch)
  install(CODE "file(CREATE_LINK ../../${CMAKE_INSTALL_BINDIR}/lslam-ros
                \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/latentslam/lslam-ros SYMBOLIC)")
endif()
