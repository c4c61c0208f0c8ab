// Small texts for messages, and the one CSV field splitter the readers of text files share.
#pragma once

#include <string>
#include <vector>

namespace lslam {

// "640x480".
std::string SizeText(int width, int height);
// `v` as a stream prints it: 6 significant digits ("0.1", "30", "1e-07").
std::string NumberText(double v);
// The fields of one CSV line, split at every comma (no quoting rules: a comma always splits),
// each with the spaces around it trimmed and one pair of enclosing double quotes removed
// (`"a", b` -> {a, b}).
std::vector<std::string> SplitCsvFields(const std::string& line);

}  // namespace lslam
