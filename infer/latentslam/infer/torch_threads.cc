#include "latentslam/infer/torch_threads.h"

#include <ATen/Parallel.h>

#include <unistd.h>

#include <cstdlib>
#include <thread>

namespace lslam::infer {

int SetTorchThreads(int requested) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(requested > 0 ? requested : cores);
  return TorchThreads();
}

int TorchThreads() { return at::get_num_threads(); }

void LimitOpenMpSpinning(char** argv) {
  if (std::getenv("GOMP_SPINCOUNT") != nullptr || std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  setenv("GOMP_SPINCOUNT", "10000", 1);
  execv("/proc/self/exe", argv);  // returns only on failure: go on with the default spinning
}

std::string OpenMpWaiting() {
  std::string s;
  for (const char* name : {"GOMP_SPINCOUNT", "OMP_WAIT_POLICY"}) {
    if (const char* v = std::getenv(name)) s += (s.empty() ? "" : ", ") + std::string(name) + "=" + v;
  }
  return s.empty() ? "libgomp's default" : s;
}

}  // namespace lslam::infer
