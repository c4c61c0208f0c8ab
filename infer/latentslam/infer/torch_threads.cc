#include "latentslam/infer/torch_threads.h"

#include <ATen/Parallel.h>

#include <thread>

namespace lslam::infer {

int SetTorchThreads(int requested) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(requested > 0 ? requested : cores);
  return TorchThreads();
}

int TorchThreads() { return at::get_num_threads(); }

}  // namespace lslam::infer
