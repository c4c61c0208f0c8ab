# The `latentslam` Python module (docs/python.md), where Debian's pybind11-dev and python3-dev are
# installed; installed beside the C++ package, under lib/python3/dist-packages.
add_library(lslam_python_session STATIC slam_session.cc)
target_include_directories(lslam_python_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lslam_python_session PUBLIC lslam_view_cells_setup)
lslam_warnings(lslam_python_session)

pybind11_add_module(latentslam_python module.cc)
target_link_libraries(latentslam_python PRIVATE lslam_python_session)
set_target_properties(latentslam_python PROPERTIES
  OUTPUT_NAME latentslam
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python
  INSTALL_RPATH "$ORIGIN/../..")
install(TARGETS latentslam_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
lslam_warnings(latentslam_python)
