// Safe stops for long work (lslam-run): the first SIGINT or SIGTERM only asks the work to stop,
// and the work checks StopRequested() between frames, then writes its outputs as usual. A second
// signal exits at once with 128 + the signal, after removing every temporary file still open
// (RemoveTemporariesNow), so neither way leaves a half-written file behind.
#pragma once

#include <atomic>

namespace lslam {

// Installs the handlers for SIGINT and SIGTERM (once per process; later calls do nothing).
void InstallStopHandlers();

// The flag the first signal sets (for loops that take a pointer to it).
const std::atomic<bool>& StopFlag();
inline bool StopRequested() { return StopFlag().load(); }
// The signal that asked for the stop (0 when none did).
int StopSignal();

}  // namespace lslam
