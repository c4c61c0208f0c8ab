// A trial read of a flight without checksums in a child process. HDF5 files written before the
// format's checksums (superblock version 0 or 1: other tools' flights, and latentslam's before
// docs/flight-format.md's "Checksums") can be damaged in ways that make Debian's libhdf5 1.10.8
// itself crash or loop forever (docs/robustness.md). Reading such a file once in a child, with a
// time limit, turns that into one error naming the file instead of killing or hanging the app.
#pragma once

#include <filesystem>

namespace lslam {

// Whether `path` starts with an HDF5 superblock of version 2 or later (checksummed metadata).
// False for older superblocks, for files that are not HDF5 and for files it cannot read.
bool HasChecksummedSuperblock(const std::filesystem::path& path);

// Forks; the child opens `path` as a flight and reads every frame. Returns when that worked;
// throws DataError naming the file with the child's own error, or saying that libhdf5 crashed or
// did not finish within `seconds`. Meant for a process that is not yet running other threads
// inside HDF5 (as the apps are when they open their inputs).
void TrialReadInChildProcess(const std::filesystem::path& path, double seconds);

// The probe's time limit for a file of `bytes`: kTrialReadBaseSeconds plus the time to read it at
// kTrialReadSlowBytesPerSecond (a seventeenth of the 70 MB/s at which the probe read a 43 MB
// lab-test flight here, docs/robustness.md),
// or the environment's LSLAM_FLIGHT_PROBE_SECONDS when set (for measurements).
inline constexpr double kTrialReadBaseSeconds = 5.0;
inline constexpr double kTrialReadSlowBytesPerSecond = 4e6;
double TrialReadSeconds(double bytes);

}  // namespace lslam
