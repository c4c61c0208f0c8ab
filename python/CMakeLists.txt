# The `latentslam` Python module (docs/python.md), where Debian's pybind11-dev and python3-dev are
# installed; installed beside the C++ package, under lib/python3/dist-packages.
# NO_EXTRAS: no link-time optimisation (a 1-file module gains nothing, and LTO's own warnings)
pybind11_add_module(latentslam_python NO_EXTRAS module.cc)
target_link_libraries(latentslam_python PRIVATE lslam_mapper)
set_target_properties(latentslam_python PROPERTIES
  OUTPUT_NAME latentslam
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python
  INSTALL_RPATH "$ORIGIN/../..")
lslam_warnings(latentslam_python)
install(TARGETS latentslam_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
