# A stand-in for a drone's flight stack: an outside project that finds the installed latentslam
# package and links the onboard runtime.
cmake_minimum_required(VERSION 3.25)
project(lslam_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(latentslam 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE latentslam::infer latentslam::core)
