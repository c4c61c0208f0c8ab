// The part of the experience graph a loop closure moves, for a local least-squares solve: the
// experiences nearest to the closing link, counted in links. A closure corrects the drift of the
// loop it closes; far along the graph its pull is small, and solving only the near part keeps a
// closure's cost bounded by the window, not by the map (a whole-graph solve is 90 ms at 100,000
// experiences, docs/BENCHMARKS.md). The far part holds still as the window's anchor, as a local
// bundle adjustment holds the keyframes outside its window; ExperienceMap grows the window until
// a larger one no longer moves it (least_squares_window_settle_m).
#pragma once

#include <vector>

#include "latentslam/slam/experience_graph.h"

namespace lslam {

// Up to `budget` experiences nearest to link `seed`'s two ends, breadth-first through the links
// in either direction (the two ends first); experience 0, the map's anchor, is neither among
// them nor gone through (beyond it the graph is pinned by it). Sorted by id.
std::vector<int> NearestExperiences(const std::vector<Experience>& experiences,
                                    const std::vector<ExperienceLink>& links, int seed, int budget);

}  // namespace lslam
