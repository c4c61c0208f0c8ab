cmake_minimum_required(VERSION 3.25)
project(latentslam VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: the SLAM core and the trainer are useless at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LSLAM_BUILD_BENCHMARKS "Build the Google Benchmark suite (tools/bench)" ON)
option(LSLAM_USE_CCACHE "Compile through ccache when it is installed" ON)
option(LSLAM_FUZZ "Build only lib/ and the libFuzzer targets of tests/fuzz, instrumented (needs clang)" OFF)

if(LSLAM_USE_CCACHE)
  find_program(CCACHE_PROGRAM ccache)
  if(CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  endif()
endif()

include(GNUInstallDirs)
include(cmake/LatentslamWarnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres 2 REQUIRED)  # the robust back end (lib/latentslam/slam/robust_pose_graph.h)
# hnswlib: header only, for the approximate view-cell search (lib/latentslam/slam/cell_index.h).
find_path(HNSWLIB_INCLUDE_DIR hnswlib/hnswlib.h REQUIRED)

if(LSLAM_FUZZ)
  # The readers of untrusted input under libFuzzer and AddressSanitizer (docs/robustness.md):
  # lib/ is instrumented for coverage, libtorch and the apps are not built.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LSLAM_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(lib)
  add_subdirectory(tests/fuzz)
  return()
endif()

# LSLAM_SANITIZE=address,undefined or =thread: the whole project under gcc's sanitizers
# (tools/sanitize.sh; CI runs both). Dependencies are not instrumented; the Python module and the
# benchmarks are not built, since Debian's python3 is not either.
set(LSLAM_SANITIZE "" CACHE STRING "Sanitizers to build with: address,undefined or thread (empty: none)")
if(LSLAM_SANITIZE)
  if(NOT LSLAM_SANITIZE MATCHES "^(address,undefined|thread)$")
    message(FATAL_ERROR "LSLAM_SANITIZE: expected address,undefined or thread, got ${LSLAM_SANITIZE}")
  endif()
  add_compile_options(-fsanitize=${LSLAM_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${LSLAM_SANITIZE})
  set(LSLAM_BUILD_PYTHON OFF CACHE BOOL "" FORCE)
  set(LSLAM_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
endif()

find_package(Torch REQUIRED)

add_subdirectory(lib)
add_subdirectory(train)
add_subdirectory(infer)
add_subdirectory(ros)
add_subdirectory(apps)
# The Python module (python/, docs/python.md), where pybind11 and Python's headers are installed
# (Debian pybind11-dev, python3-dev). Built for Debian's python3, whose numpy and pytest the tests
# use, unless -DPython3_EXECUTABLE says otherwise.
option(LSLAM_BUILD_PYTHON "Build the latentslam Python module" ON)
set(LSLAM_HAVE_PYTHON OFF)
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # also the tests' interpreter, module or not
endif()
if(LSLAM_BUILD_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    set(LSLAM_HAVE_PYTHON ON)
    add_subdirectory(python)
  else()
    message(STATUS "latentslam: no Python module (install pybind11-dev and python3-dev)")
  endif()
endif()
if(LSLAM_BUILD_BENCHMARKS)
  add_subdirectory(tools/bench)
endif()

if(LSLAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install: apps, libraries, headers and an exported CMake package ----------------------
include(CMakePackageConfigHelpers)
install(EXPORT latentslamTargets
        NAMESPACE latentslam::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/latentslam)
configure_package_config_file(cmake/latentslamConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/latentslamConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/latentslam)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/latentslamConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/latentslamConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/latentslamConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/latentslam)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/latentslam/configs)
install(DIRECTORY data/models DESTINATION ${CMAKE_INSTALL_DATADIR}/latentslam OPTIONAL)
