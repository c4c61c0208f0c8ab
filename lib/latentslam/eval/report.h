// lslam-eval's report: several evaluated maps side by side.
#pragma once

#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "latentslam/eval/map_evaluation.h"

namespace lslam {

// report.json, report.md, pr_curves.png and maps/<name>.png in `out` (atomically each).
void WriteReport(const std::filesystem::path& out, const std::vector<MapEvaluation>& runs,
                 const nlohmann::json& context);

}  // namespace lslam
