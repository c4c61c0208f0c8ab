// Uses the installed headers and libraries: the flight reader's validation and libtorch threads.
#include <iostream>

#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/flight.h"
#include "latentslam/util/errors.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  try {
    lslam::FlightReader flight(argv[1]);
    std::cout << lslam::Summarize(flight) << "\n";
  } catch (const lslam::DataError& e) {
    std::cout << "rejected: " << e.what() << "\n";
  }
  std::cout << "torch threads: " << lslam::infer::SetTorchThreads(1) << "\n";
  return 0;
}
