// libtorch's intra-op thread count. On these machines libtorch starts with one thread unless
// told otherwise, so every tool sets it explicitly.
#pragma once

namespace lslam::infer {

// Sets libtorch's intra-op threads: `requested` > 0 is taken as is, 0 means every core.
// Returns the count libtorch now reports.
int SetTorchThreads(int requested);

// libtorch's current intra-op thread count.
int TorchThreads();

}  // namespace lslam::infer
