// lslam-eval's report: several evaluated maps side by side.
#pragma once

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "latentslam/eval/map_evaluation.h"

namespace lslam {

// report.json, report.md, pr_curves.png, maps/<name>.png and maps/<name>.html (io/map_viewer.h)
// and config.json (`config`) in `out`, all or nothing: staged, then renamed into place together (io/run_manifest.h,
// StagedOutputs). A failure leaves `out` as it was, and removes it when this created it.
void WriteReport(const std::filesystem::path& out, const std::vector<MapEvaluation>& runs,
                 const nlohmann::json& context, const nlohmann::json& config);

}  // namespace lslam
