// libtorch's intra-op thread count. On these machines libtorch starts with one thread unless
// told otherwise, so every tool sets it explicitly.
#pragma once

#include <string>

namespace lslam::infer {

// Sets libtorch's intra-op threads: `requested` > 0 is taken as is, 0 means every core.
// Returns the count libtorch now reports.
int SetTorchThreads(int requested);

// libtorch's current intra-op thread count.
int TorchThreads();

// libtorch's OpenMP runtime (libgomp) lets an idle thread spin 300,000 times before it sleeps.
// With another process on the cores that waste halves training (docs/training.md, "Threads").
// Unless GOMP_SPINCOUNT or OMP_WAIT_POLICY is set, this sets GOMP_SPINCOUNT=10000 and, since
// libgomp reads it only as it loads, runs the program again in place (execv of /proc/self/exe
// with `argv`). Call first thing in main. Returns only when nothing needed changing (or the
// exec failed).
void LimitOpenMpSpinning(char** argv);

// How libgomp's idle threads wait, for logs: "GOMP_SPINCOUNT=N", "OMP_WAIT_POLICY=P" or
// "libgomp's default".
std::string OpenMpWaiting();

}  // namespace lslam::infer
