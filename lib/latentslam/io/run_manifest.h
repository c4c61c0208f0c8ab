// A run folder as one whole. lslam-run writes summary.json last, with the size and checksum of
// every other output ("files") and the flight it mapped ("flight"); the summary.json of a run
// that was there before is removed only when the new run first replaces one of its files (a
// periodic save, or the final commit). A folder is therefore finished exactly when its
// summary.json lists files that all match: a run killed while writing, or files mixed from two
// runs, are refused by CheckRunFolder instead of being evaluated as one run.
//
// Outputs are staged (StagedOutputs): written whole into a staging folder beside them, then
// renamed into place together, so that a failure or a second Ctrl-C while they are written leaves
// the folder as it was (the last complete save), never half old and half new.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "latentslam/io/flight.h"

namespace lslam {

// {"map.json": {"bytes": N, "fnv1a64": "..."}, ...} of `files` in `dir`.
nlohmann::json RunManifest(const std::filesystem::path& dir, const std::vector<std::string>& files);

// Throws DataError naming the folder or the file when `dir` has no summary.json, its summary has
// no "files", or a listed file is missing or differs from what the summary says.
void CheckRunFolder(const std::filesystem::path& dir);

// FNV-1a over a flight's tracks: shapes, timestamps, actions and their names, odometry, ground
// truth and its columns; everything lslam-eval scores a run against. The frames are left out:
// hashing the tracks does not grow with the image size (0.14 ms for lab-test's 1,500 frames,
// measured, against 66 ms for the file's 43 MB at 650 MB/s), and a flight rewritten with the same
// content (another HDF5 layout, compression, or HDF5's object time stamps) keeps its identity.
std::string TracksChecksum(const FlightTracks& tracks);

// {"path": ..., "frames": N, "tracks_fnv1a64": ...}: the flight a run mapped, for summary.json.
nlohmann::json FlightIdentity(const std::filesystem::path& path, const FlightTracks& tracks);

// Throws DataError (naming the run's summary.json, both flights and their checksums) when the
// run's summary does not name `flight` by its tracks' checksum: a run of another flight, or one
// that did not map a flight file at all.
void CheckRunFlight(const std::filesystem::path& run_dir, const nlohmann::json& summary, const FlightReader& flight);

// Files written into `dir` all at once. Each Write() goes into a staging folder inside `dir`
// (".staging-PID", created on the first write); Commit() renames every staged file into place,
// after checking that none would land on a folder, and removes the staging folder. Destroyed
// without Commit() (an exception, or a second signal: StopSignals' ExitIfStoppedTwice), the
// staging folder goes and `dir` keeps what it had; a `dir` this object created is removed when it
// is left empty. The staging folders that processes which no longer run left in `dir` (a kill -9)
// are removed on construction (RemoveStaleStaging).
class StagedOutputs {
 public:
  explicit StagedOutputs(std::filesystem::path dir);
  ~StagedOutputs();
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;

  // Where `name` (relative to dir, e.g. "maps/a.png") is staged; its folder exists. The caller
  // writes the file there (atomically, as every writer does).
  std::filesystem::path Stage(const std::string& name);
  // Stages `name` with `contents`.
  void Write(const std::string& name, const std::string& contents);
  // Between staged writes: on a second SIGINT/SIGTERM, removes the staging folder, the open
  // temporaries (RemoveTemporariesNow) and then the folders this created when nothing was
  // committed and they are left empty, and exits with 128 + the signal (util/stop_signal.h);
  // otherwise returns.
  void ExitIfStoppedTwice();
  // Throws naming the file when a staged one, or one of `also` (files the caller renames into
  // `dir` itself, e.g. streamed ones), would replace a folder. Changes nothing.
  void CheckTargets(const std::vector<std::string>& also = {}) const;
  // Renames every staged file into place (creating their folders), then removes the staging
  // folder. Throws naming the file when one would replace a folder (CheckTargets), before
  // anything is renamed.
  void Commit();
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_, staging_;
  std::vector<std::string> names_;
  std::vector<std::filesystem::path> made_;  // folders this object created (dir_, subfolders), outermost first
  bool committed_ = false;
};

// A staging folder's name, ".staging-<pid>" (kStagingNamePattern: group 1 the writer's pid).
inline constexpr const char* kStagingPrefix = ".staging-";
inline constexpr const char* kStagingNamePattern = R"(\.staging-([0-9]{1,9}))";

// Removes `dir`'s staging folders left by processes that no longer run (a kill -9 while
// committing); returns how many.
int RemoveStaleStaging(const std::filesystem::path& dir);

}  // namespace lslam
