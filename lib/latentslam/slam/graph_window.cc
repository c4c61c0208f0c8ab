#include "latentslam/slam/graph_window.h"

#include <algorithm>

namespace lslam {

std::vector<int> NearestExperiences(const std::vector<Experience>& experiences,
                                    const std::vector<ExperienceLink>& links, int seed, int budget) {
  std::vector<int> found;
  if (seed < 0 || seed >= int(links.size()) || budget <= 0) return found;
  // Breadth-first from the link's ends. The anchor is neither taken nor gone through: it holds
  // still, and what lies beyond it is pinned by it.
  std::vector<char> seen(experiences.size(), 0);
  seen[0] = 1;
  found.reserve(size_t(budget));
  auto visit = [&](int e) {
    if (seen[size_t(e)] || int(found.size()) >= budget) return;
    seen[size_t(e)] = 1;
    found.push_back(e);
  };
  visit(links[size_t(seed)].to);
  visit(links[size_t(seed)].from);
  // `found` is the queue itself: experiences are gone through in the order found.
  for (size_t head = 0; head < found.size() && int(found.size()) < budget; ++head) {
    const Experience& e = experiences[size_t(found[head])];
    for (int l = e.first_link_out; l >= 0; l = links[size_t(l)].next_out) visit(links[size_t(l)].to);
    for (int l = e.first_link_in; l >= 0; l = links[size_t(l)].next_in) visit(links[size_t(l)].from);
  }
  std::sort(found.begin(), found.end());
  return found;
}

}  // namespace lslam
