#include "latentslam/util/text.h"

#include <cctype>
#include <sstream>

namespace lslam {
namespace {

// `s` without the spaces around it and one pair of enclosing double quotes.
std::string TrimField(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  std::string t = s.substr(b, e - b);
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
  return t;
}

}  // namespace

std::string SizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

std::string NumberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::vector<std::string> SplitCsvFields(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(TrimField(line.substr(start, comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

}  // namespace lslam
