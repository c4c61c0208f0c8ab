// A run folder as one whole. lslam-run writes summary.json last, with the size and checksum of
// every other output ("files"); starting a run in a folder first removes the summary.json of the
// run that was there. A folder is therefore finished exactly when its summary.json lists files
// that all match: a run killed while writing, or files mixed from two runs, are refused by
// CheckRunFolder instead of being evaluated as one run.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lslam {

// {"map.json": {"bytes": N, "fnv1a64": "..."}, ...} of `files` in `dir`.
nlohmann::json RunManifest(const std::filesystem::path& dir, const std::vector<std::string>& files);

// Throws DataError naming the folder or the file when `dir` has no summary.json, its summary has
// no "files", or a listed file is missing or differs from what the summary says.
void CheckRunFolder(const std::filesystem::path& dir);

}  // namespace lslam
