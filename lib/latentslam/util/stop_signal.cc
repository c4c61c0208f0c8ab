#include "latentslam/util/stop_signal.h"

#include <signal.h>
#include <unistd.h>

#include "latentslam/util/atomic_file.h"

namespace lslam {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

void OnSignal(int sig) {
  if (g_stop.exchange(true)) {
    RemoveTemporariesNow();
    ::_exit(128 + sig);
  }
  g_signal.store(sig);
}

}  // namespace

void InstallStopHandlers() {
  static const bool installed = [] {
    struct sigaction sa {};
    sa.sa_handler = OnSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    return true;
  }();
  (void)installed;
}

const std::atomic<bool>& StopFlag() { return g_stop; }

int StopSignal() { return g_signal.load(); }

}  // namespace lslam
