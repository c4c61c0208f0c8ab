// The window of a local solve: breadth-first from the closing link, stopping at the anchor.
#include "latentslam/slam/graph_window.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "latentslam/slam/experience_map.h"

namespace lslam {
namespace {

// A ring of 10 experiences flown 0 -> 1 -> ... -> 9, closed by the link 9 -> 0 (the newest),
// and a spur 10 -> 11 off experience 5, restored into a map for its link lists.
ExperienceMap RingWithSpur() {
  std::vector<Experience> exps(12);
  std::vector<ExperienceLink> links;
  for (int i = 0; i < 9; ++i) links.push_back({i, i + 1, 1.0, 0.0, 0.0, false});
  links.push_back({5, 10, 1.0, 0.0, 0.0, false});
  links.push_back({10, 11, 1.0, 0.0, 0.0, false});
  links.push_back({9, 0, 1.0, 0.0, 0.0, true});
  ExperienceMap map(ExperienceMapOptions{}, PoseCellGrid{});
  map.Restore(exps, links);
  return map;
}

TEST(GraphWindowTest, NearestExperiencesSpreadFromTheClosureAndStopAtTheAnchor) {
  const ExperienceMap map = RingWithSpur();
  const auto& e = map.experiences();
  const auto& l = map.links();
  const int closure = int(l.size()) - 1;
  // From 9 back round the ring (0, the anchor, is neither taken nor gone through); at 5 the
  // spur (out of 5) comes before 4 (into 5).
  EXPECT_EQ(NearestExperiences(e, l, closure, 1), (std::vector<int>{9}));
  EXPECT_EQ(NearestExperiences(e, l, closure, 3), (std::vector<int>{7, 8, 9}));
  EXPECT_EQ(NearestExperiences(e, l, closure, 6), (std::vector<int>{5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(NearestExperiences(e, l, closure, 100), (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}));
  // From an odometry link in the spur.
  EXPECT_EQ(NearestExperiences(e, l, 10, 3), (std::vector<int>{5, 10, 11}));
  EXPECT_TRUE(NearestExperiences(e, l, closure, 0).empty());
  EXPECT_TRUE(NearestExperiences(e, l, int(l.size()), 5).empty()) << "no such link";
}

// A growing window (ExperienceMap, least_squares_window_settle_m) compares a window with the
// next larger one on the smaller one's experiences: each budget's window holds every smaller one.
TEST(GraphWindowTest, ALargerBudgetHoldsEverySmallerWindow) {
  const ExperienceMap map = RingWithSpur();
  const auto& e = map.experiences();
  const auto& l = map.links();
  for (const int seed : {int(l.size()) - 1, 10, 4}) {
    for (int budget = 1; budget < 12; ++budget) {
      const std::vector<int> small = NearestExperiences(e, l, seed, budget);
      const std::vector<int> large = NearestExperiences(e, l, seed, budget + 1);
      EXPECT_TRUE(std::includes(large.begin(), large.end(), small.begin(), small.end())) << seed << ", " << budget;
    }
  }
}

}  // namespace
}  // namespace lslam
