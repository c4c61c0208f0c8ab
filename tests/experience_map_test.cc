#include "latentslam/slam/experience_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace lslam {
namespace {

double Distance(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Where a true pose shows in a 21 x 21 x 36 pose-cell grid with 1 m cells, offset from the
// centre. Pose cells are faked here so the test isolates the map.
PoseCellPosition Cells(const Pose2& p) {
  auto ring = [](double v, int n) { return std::fmod(std::fmod(v, n) + n, n); };
  return {ring(10 + p.x, 21), ring(10 + p.y, 21), ring(p.yaw / (2 * kPi / 36), 36)};
}

// A 10 m square flown counter-clockwise in 1 m steps, back to the start after 40 steps.
struct Square {
  std::vector<Pose2> truth;    // 41 poses, the last equal to the first
  std::vector<Motion> motion;  // true motion into each pose (motion[0] = none)
  Square() {
    truth.push_back({});
    motion.push_back({});
    for (int side = 0; side < 4; ++side) {
      for (int i = 0; i < 10; ++i) {
        const Motion m{1.0, 0.0, i == 9 ? kPi / 2 : 0.0};
        motion.push_back(m);
        truth.push_back(Apply(truth.back(), m));
      }
    }
  }
};

// RMS distance (m) between the first 40 experiences and the true poses scaled by `scale`, after
// the best rigid 2-D alignment (closed-form Procrustes).
double ShapeError(const std::vector<Experience>& e, const std::vector<Pose2>& truth, double scale) {
  const int n = 40;
  double ax = 0, ay = 0, bx = 0, by = 0;
  for (int i = 0; i < n; ++i) {
    ax += e[i].pose.x / n;
    ay += e[i].pose.y / n;
    bx += scale * truth[i].x / n;
    by += scale * truth[i].y / n;
  }
  double dot = 0, cross = 0;
  for (int i = 0; i < n; ++i) {
    const double px = e[i].pose.x - ax, py = e[i].pose.y - ay;
    const double qx = scale * truth[i].x - bx, qy = scale * truth[i].y - by;
    dot += px * qx + py * qy;
    cross += px * qy - py * qx;
  }
  const double th = std::atan2(cross, dot), c = std::cos(th), s = std::sin(th);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double px = e[i].pose.x - ax, py = e[i].pose.y - ay;
    const double rx = c * px - s * py - (scale * truth[i].x - bx);
    const double ry = s * px + c * py - (scale * truth[i].y - by);
    sum += rx * rx + ry * ry;
  }
  return std::sqrt(sum / n);
}

// RatSLAM's rule alone for making experiences (a new view or pose-cell place), without
// new_experience_m / _deg, for the tests of that rule.
ExperienceMapOptions RatSlamExperiences() {
  ExperienceMapOptions o;
  o.new_experience_m = 0;
  o.new_experience_deg = 0;
  return o;
}

// Odometry that overstates distance by 5% and drifts 1.5 degrees per step to the left.
Motion Drifted(const Motion& m) { return {m.forward_m * 1.05, m.left_m, m.yaw_rad + 0.026}; }

TEST(ExperienceMapTest, ExperiencesArePlacedByOdometry) {
  ExperienceMap map(ExperienceMapOptions{}, PoseCellGrid{});
  Pose2 truth;
  const std::vector<Motion> motions = {{}, {1.0, 0.5, 0.3}, {2.0, -1.0, -1.2}, {0.5, 0, 3.0}};
  for (size_t i = 0; i < motions.size(); ++i) {
    truth = Apply(truth, motions[i]);
    const ExperienceStep s = map.Step(motions[i], static_cast<int>(i), Cells(truth));
    EXPECT_TRUE(s.created);
    EXPECT_FALSE(s.loop_closure);
    EXPECT_EQ(s.experience, static_cast<int>(i));
    EXPECT_NEAR(map.experiences()[i].pose.x, truth.x, 1e-12);
    EXPECT_NEAR(map.experiences()[i].pose.y, truth.y, 1e-12);
    EXPECT_NEAR(WrapAngle(map.experiences()[i].pose.yaw - truth.yaw), 0, 1e-12);
  }
  ASSERT_EQ(map.links().size(), 3u);
  EXPECT_EQ(map.links()[1].from, 1);
  EXPECT_EQ(map.links()[1].to, 2);
  EXPECT_NEAR(map.links()[1].distance_m, std::hypot(2.0, 1.0), 1e-12);
  EXPECT_NEAR(map.links()[1].heading_rad, std::atan2(-1.0, 2.0), 1e-12);
  EXPECT_NEAR(map.links()[1].facing_rad, -1.2, 1e-12);
}

TEST(ExperienceMapTest, SameViewAndPlaceKeepsTheCurrentExperience) {
  ExperienceMap map(RatSlamExperiences(), PoseCellGrid{});
  map.Step({}, 0, Cells({}));
  // Creeping forward with the same view: no new experience until the pose cells move > 2 cells.
  for (int i = 1; i <= 4; ++i) {
    const ExperienceStep s = map.Step({0.5, 0, 0}, 0, Cells({0.5 * i, 0, 0}));
    EXPECT_FALSE(s.created) << i;
    EXPECT_EQ(s.experience, 0);
  }
  EXPECT_NEAR(map.pose().x, 2.0, 1e-12);
  EXPECT_TRUE(map.Step({0.5, 0, 0}, 0, Cells({2.5, 0, 0})).created);
  EXPECT_NEAR(map.experiences()[1].pose.x, 2.5, 1e-12);
}

// The view and the pose cells can stay on one experience while the platform flies on (after a
// closure, the attractor and the view keep recalling the old place): RatSLAM then makes no node
// along the way. With new_experience_m / _deg the map makes one, linked by odometry, each time the
// platform has left the current one by more than that: 5 m in 0.25 m steps with a 1 m limit make
// a node every 1.25 m; turning 90 degrees on the spot in 10 degree steps with a 25 degree limit
// makes one every 30 degrees.
TEST(ExperienceMapTest, ExperiencesFollowThePlatform) {
  for (const bool follow : {false, true}) {
    ExperienceMapOptions options = RatSlamExperiences();
    options.new_experience_m = follow ? 1.0 : 0.0;
    options.new_experience_deg = follow ? 25.0 : 0.0;
    ExperienceMap map(options, PoseCellGrid{});
    map.Step({}, 0, Cells({}));
    double worst_offset = 0;
    for (int i = 1; i <= 20; ++i) {
      const ExperienceStep s = map.Step({0.25, 0, 0}, 0, Cells({}));
      EXPECT_EQ(s.created, follow && i % 5 == 0) << i;
      worst_offset = std::max(worst_offset, std::hypot(map.since_current().x, map.since_current().y));
    }
    EXPECT_NEAR(worst_offset, follow ? 1.0 : 5.0, 1e-9);
    ASSERT_EQ(map.experiences().size(), follow ? 5u : 1u);
    EXPECT_NEAR(map.experiences().back().pose.x, follow ? 5.0 : 0.0, 1e-12);
    EXPECT_NEAR(map.pose().x, 5.0, 1e-12);
    for (int i = 1; i <= 9; ++i) map.Step({0, 0, 10 * kPi / 180}, 0, Cells({}));
    EXPECT_EQ(map.experiences().size(), follow ? 8u : 1u);
    EXPECT_NEAR(map.experiences().back().pose.yaw, follow ? kPi / 2 : 0.0, 1e-12);
    EXPECT_EQ(map.links().size(), map.experiences().size() - 1) << "each linked by odometry";
  }
}

// Frames without a view (the uncertainty limit refused them) decide nothing, but with
// new_experience_m the platform still gets a node every so often: view cell -1, which no view
// recalls; the next view goes on from it. A restored map keeps such nodes.
TEST(ExperienceMapTest, FramesWithoutAViewGetNodesThatNoViewRecalls) {
  ExperienceMapOptions options;
  options.new_experience_m = 1.0;
  ExperienceMap map(options, PoseCellGrid{});
  map.Step({}, 0, Cells({}));
  for (int i = 1; i <= 12; ++i) EXPECT_EQ(map.Step({0.25, 0, 0}, -1, Cells({})).created, i % 5 == 0) << i;
  ASSERT_EQ(map.experiences().size(), 3u);
  EXPECT_EQ(map.experiences()[2].view_cell, -1);
  EXPECT_NEAR(map.experiences()[2].pose.x, 2.5, 1e-12);
  const ExperienceStep s = map.Step({0.25, 0, 0}, 1, Cells({3.25, 0, 0}));
  EXPECT_TRUE(s.created);
  EXPECT_EQ(map.links().back().from, 2) << "linked on from the last node";
  ExperienceMap restored(options, PoseCellGrid{});
  restored.Restore(map.experiences(), map.links());
  EXPECT_EQ(restored.experiences()[2].view_cell, -1);
  EXPECT_EQ(restored.experiences().size(), 4u);
}

// The square with drifted odometry: the start's view cell recurs at the start's pose-cell
// position, the map links back and relaxation closes the gap that the drift left.
TEST(ExperienceMapTest, ClosingASquareLoopPullsTheEndBackToTheStart) {
  const Square sq;
  ExperienceMapOptions options;
  options.gate.closure_gate_m = 0;  // RatSLAM's closure, without the odometry gate
  ExperienceMap map(options, PoseCellGrid{});
  Pose2 odometry;
  for (int i = 0; i < 40; ++i) {
    odometry = Apply(odometry, Drifted(sq.motion[i]));
    const ExperienceStep s = map.Step(Drifted(sq.motion[i]), i, Cells(sq.truth[i]));
    ASSERT_TRUE(s.created) << i;
  }
  odometry = Apply(odometry, Drifted(sq.motion[40]));
  const double gap_before = Distance(odometry, map.experiences()[0].pose);
  EXPECT_GT(gap_before, 5.0);  // the drift leaves the loop wide open
  const double shape_before = ShapeError(map.experiences(), sq.truth, 1.05);
  EXPECT_GT(shape_before, 1.5);

  const ExperienceStep close = map.Step(Drifted(sq.motion[40]), 0, Cells(sq.truth[40]));
  EXPECT_FALSE(close.created);
  EXPECT_TRUE(close.loop_closure);
  EXPECT_EQ(close.experience, 0);
  ASSERT_EQ(map.links().size(), 40u);
  EXPECT_EQ(map.links().back().from, 39);
  EXPECT_EQ(map.links().back().to, 0);

  // The closing experience is pulled back to its 1 m (odometry: 1.05 m) link to the start
  // (it was 6.5 m off), and the shape of the whole loop improves: measured RMS residual 1.79 m
  // open, 1.14 m after the closing frame's 10 loops, 0.07 m after 100 more, 0 converged.
  const auto& e = map.experiences();
  const double shape_closed = ShapeError(e, sq.truth, 1.05);
  EXPECT_NEAR(Distance(e[39].pose, e[0].pose), 1.05, 0.01);
  map.Relax(200);
  EXPECT_NEAR(Distance(e[39].pose, e[0].pose), 1.05, 0.01);
  EXPECT_LT(ShapeError(e, sq.truth, 1.05), 0.05);
  EXPECT_LT(shape_closed, shape_before);
  for (int corner = 0; corner < 4; ++corner) {
    EXPECT_NEAR(Distance(e[corner * 10].pose, e[(corner * 10 + 10) % 40].pose), 10.5, 0.05) << corner;
  }
}

TEST(ExperienceMapTest, RecurringViewFarAwayInPoseCellsMakesANewExperience) {
  ExperienceMap map(ExperienceMapOptions{}, PoseCellGrid{});
  map.Step({}, 0, Cells({}));
  for (int i = 1; i <= 5; ++i) map.Step({1, 0, 0}, i, Cells({1.0 * i, 0, 0}));
  // View cell 0 again (a look-alike aisle), but 6 cells from where it was learnt.
  const ExperienceStep s = map.Step({1, 0, 0}, 0, Cells({6, 0, 0}));
  EXPECT_TRUE(s.created);
  EXPECT_FALSE(s.loop_closure);
  EXPECT_EQ(s.experience, 6);
  EXPECT_EQ(map.experiences()[6].view_cell, 0);
  for (const ExperienceLink& l : map.links()) EXPECT_NE(l.to, 0);
  // The same view at the start's pose-cell position (and facing) does close.
  map.Step({1, 0, 0}, 7, Cells({7, 0, 0}));
  const ExperienceStep back = map.Step({-7, 0, 0}, 0, Cells({0.5, 0, 0}));
  EXPECT_TRUE(back.loop_closure);
  EXPECT_EQ(back.experience, 0);
}

TEST(ExperienceMapTest, RetracingAKnownRouteAddsNoLinks) {
  ExperienceMap map(ExperienceMapOptions{}, PoseCellGrid{});
  for (int i = 0; i < 5; ++i) map.Step({i ? 1.0 : 0.0, 0, 0}, i, Cells({1.0 * i, 0, 0}));
  ASSERT_EQ(map.links().size(), 4u);
  // Fly back over the same places facing the same way (pose cells see the same heading).
  const ExperienceStep back = map.Step({-4, 0, 0}, 0, Cells({0, 0, 0}));
  EXPECT_TRUE(back.loop_closure);  // 4 -> 0 is new
  for (int i = 1; i < 5; ++i) {
    const ExperienceStep s = map.Step({1, 0, 0}, i, Cells({1.0 * i, 0, 0}));
    EXPECT_FALSE(s.created) << i;
    EXPECT_FALSE(s.loop_closure) << i;
    EXPECT_EQ(s.experience, i);
  }
  EXPECT_EQ(map.links().size(), 5u);
  EXPECT_EQ(map.experiences().size(), 5u);
}

// The odometry gate: the same drifted square, where the loop's end lies > 5 m from the start.
// A gate of 1 m refuses the closure (a new experience instead); one that grows by 0.2 m per
// metre flown since the last closure (40 m here) accepts it.
TEST(ExperienceMapTest, OdometryGateRefusesClosuresThatOdometryContradicts) {
  const Square sq;
  for (const double per_m : {0.0, 0.2}) {
    ExperienceMapOptions options;
    options.gate.closure_gate_m = 1.0;
    options.gate.closure_gate_per_m = per_m;
    options.gate.closure_sequence = 1;  // the wider gate alone
    options.gate.closure_sequence_turn_deg = 0;
    ExperienceMap map(options, PoseCellGrid{});
    for (int i = 0; i < 40; ++i) map.Step(Drifted(sq.motion[i]), i, Cells(sq.truth[i]));
    const ExperienceStep s = map.Step(Drifted(sq.motion[40]), 0, Cells(sq.truth[40]));
    EXPECT_EQ(s.loop_closure, per_m > 0) << per_m;
    EXPECT_EQ(s.refused_closure, per_m == 0) << per_m;
    EXPECT_EQ(s.created, per_m == 0) << per_m;
  }
}

// The same closure with least-squares relaxation: the closing frame alone brings the loop to its
// shape (RatSLAM's relaxation: 1.14 m after that frame, above), and no later frame moves it.
TEST(ExperienceMapTest, LeastSquaresClosesTheSquareOnTheClosingFrame) {
  const Square sq;
  ExperienceMapOptions options;
  options.gate.closure_gate_m = 0;
  options.least_squares_iterations = 10;
  ExperienceMap map(options, PoseCellGrid{});
  for (int i = 0; i < 40; ++i) map.Step(Drifted(sq.motion[i]), i, Cells(sq.truth[i]));
  EXPECT_GT(ShapeError(map.experiences(), sq.truth, 1.05), 1.5);
  ASSERT_TRUE(map.Step(Drifted(sq.motion[40]), 0, Cells(sq.truth[40])).loop_closure);
  const double closed = ShapeError(map.experiences(), sq.truth, 1.05);
  EXPECT_LT(closed, 0.05);
  ASSERT_EQ(map.links().size(), 40u);
  for (size_t l = 0; l < 39; ++l) EXPECT_FALSE(map.links()[l].loop_closure) << l;
  EXPECT_TRUE(map.links().back().loop_closure) << "the closing link is marked as one";
  const Pose2 start = map.experiences()[0].pose;
  EXPECT_EQ(start.x, 0);
  EXPECT_EQ(start.y, 0);
  map.Step(Drifted(sq.motion[1]), 1, Cells(sq.truth[1]));  // on round the known loop
  EXPECT_EQ(ShapeError(map.experiences(), sq.truth, 1.05), closed);
}

// The drifted square flown to its closing frame after `tail` metres of straight flight, with a
// least-squares window of `window` that grows while its edge moves more than `settle_m` (0: a
// window of fixed size). With frames = 40 the flight stops one frame short of the closure.
ExperienceMap ClosedSquare(int window, double settle_m = 0, int tail = 0, int frames = 41) {
  const Square sq;
  ExperienceMapOptions options;
  options.gate.closure_gate_m = 0;
  options.least_squares_iterations = 10;
  options.least_squares_window = window;
  options.least_squares_window_settle_m = settle_m;
  ExperienceMap map(options, PoseCellGrid{});
  Pose2 flown;
  for (int i = 0; i < tail; ++i) {  // view cells of their own, far below the square in the grid
    flown = Apply(flown, Motion{1.0, 0.0, 0.0});
    map.Step(Drifted(Motion{1.0, 0.0, 0.0}), 1000 + i, Cells({flown.x, flown.y - 5.0, 0.0}));
  }
  for (int i = 0; i < frames; ++i) map.Step(Drifted(sq.motion[i]), i % 40, Cells(sq.truth[i]));
  return map;
}

// The most any coordinate of any experience differs between two maps (m, or rad of heading).
double LargestDifference(const std::vector<Experience>& a, const std::vector<Experience>& b) {
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    d = std::max({d, std::abs(a[i].pose.x - b[i].pose.x), std::abs(a[i].pose.y - b[i].pose.y),
                  std::abs(WrapAngle(a[i].pose.yaw - b[i].pose.yaw))});
  }
  return d;
}

// How far the closing link's two ends are from where the link puts them (m).
double ClosureMisfit(const ExperienceMap& map, const std::vector<Experience>& e) {
  const ExperienceLink& closing = map.links().back();
  const Motion now = Between(e[closing.from].pose, e[closing.to].pose), said = LinkStep(closing);
  return std::hypot(now.forward_m - said.forward_m, now.left_m - said.left_m);
}

// A window holding every experience but the anchor is the whole solve, to the bit.
TEST(ExperienceMapTest, AWindowOverTheWholeGraphIsTheWholeSolve) {
  const ExperienceMap whole = ClosedSquare(0), windowed = ClosedSquare(39);
  ASSERT_TRUE(whole.links().back().loop_closure);
  ASSERT_EQ(whole.experiences().size(), 40u);
  for (size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(windowed.experiences()[i].pose.x, whole.experiences()[i].pose.x) << i;
    EXPECT_EQ(windowed.experiences()[i].pose.y, whole.experiences()[i].pose.y) << i;
    EXPECT_EQ(windowed.experiences()[i].pose.yaw, whole.experiences()[i].pose.yaw) << i;
  }
}

// A window of W round the closure 39 -> 0 frees experiences 40 - W ... 39 (graph_window.h: not
// past the anchor, 0): only they move, the rest keep their odometry poses, and the closure's
// misfit goes into the window's links. With W = 38 the window and its edge (0 and 1) are every
// experience, in another order than the map's.
TEST(ExperienceMapTest, AWindowedSolveMovesOnlyTheExperiencesNearTheClosure) {
  // The same flight unsolved (one frame short of the closure): every pose is the odometry's.
  const Square sq;
  ExperienceMapOptions options;
  options.gate.closure_gate_m = 0;
  ExperienceMap unsolved(options, PoseCellGrid{});
  for (int i = 0; i < 40; ++i) unsolved.Step(Drifted(sq.motion[i]), i, Cells(sq.truth[i]));
  const std::vector<Experience> before = unsolved.experiences();
  for (const int window : {10, 38}) {
    const ExperienceMap windowed = ClosedSquare(window);
    ASSERT_EQ(windowed.experiences().size(), before.size());
    const auto& after = windowed.experiences();
    for (int i = 0; i < 40; ++i) {
      const Pose2 &a = after[size_t(i)].pose, &b = before[size_t(i)].pose;
      if (i >= 40 - window) {
        EXPECT_TRUE(a.x != b.x || a.y != b.y || a.yaw != b.yaw) << window << ": " << i << " is free";
      } else {
        EXPECT_TRUE(a.x == b.x && a.y == b.y && a.yaw == b.yaw) << window << ": " << i << " is held still";
      }
    }
    // The closure weighs as a 0.1 m link against the window's 1 m links (at least ten): at the
    // optimum it keeps about 0.1 / (0.1 + 10) of the misfit or less, well inside a tenth.
    const double misfit_before = ClosureMisfit(windowed, before), misfit_after = ClosureMisfit(windowed, after);
    EXPECT_GT(misfit_before, 1.0);
    EXPECT_LT(misfit_after, 0.1 * misfit_before) << window << ": " << misfit_after << " of " << misfit_before;
    EXPECT_LT(ShapeError(after, sq.truth, 1.05), ShapeError(before, sq.truth, 1.05)) << window;
  }
}

// The square's closure pulls round the whole loop: a window of 10 that grows until one twice as
// large moves it by no more than 1 mm ends where the whole solve does (10, 20, then the whole).
// Both stop once a Gauss-Newton (or chord) step moves no pose by more than 1 mm, which near the
// optimum, where each step is far smaller than the last, leaves each within about that of it, so
// within 2 mm of each other. A
// window held at 10 leaves the far side of the loop where odometry put it, decimetres from the fit.
TEST(ExperienceMapTest, AGrowingWindowReachesRoundTheWholeLoop) {
  const ExperienceMap whole = ClosedSquare(0), grown = ClosedSquare(10, 0.001), held = ClosedSquare(10, 0);
  ASSERT_TRUE(whole.links().back().loop_closure);
  ASSERT_EQ(grown.experiences().size(), whole.experiences().size());
  EXPECT_LE(LargestDifference(grown.experiences(), whole.experiences()), 0.002);
  EXPECT_GT(LargestDifference(held.experiences(), whole.experiences()), 0.1);
}

// After 700 m of straight flight the square closes onto its own first experience: the tail is a
// chain hanging off the loop, whose links the fit keeps exact wherever the loop goes, so the
// closure moves nothing of it. The window grows until a larger one changes nothing: 10, 20, 40,
// 80 experiences (the loop and 40 of the tail), then 160, which moves the 80 by nothing. So the
// tail's first 50 experiences are never solved and keep their odometry poses to the bit, and
// every experience ends within 2 mm of the whole solve's (as above).
TEST(ExperienceMapTest, AGrowingWindowStopsWhereTheClosureStopsPulling) {
  const int tail = 700;
  const ExperienceMap before = ClosedSquare(0, 0, tail, 40), whole = ClosedSquare(0, 0, tail),
                      grown = ClosedSquare(10, 0.001, tail);
  ASSERT_TRUE(whole.links().back().loop_closure);
  ASSERT_EQ(whole.experiences().size(), size_t(tail + 40));
  ASSERT_EQ(grown.experiences().size(), whole.experiences().size());
  EXPECT_LE(LargestDifference(grown.experiences(), whole.experiences()), 0.002);
  for (int i = 0; i < 50; ++i) {
    const Pose2 &a = grown.experiences()[size_t(i)].pose, &b = before.experiences()[size_t(i)].pose;
    EXPECT_TRUE(a.x == b.x && a.y == b.y && a.yaw == b.yaw) << i << " was solved";
  }
  // The loop itself did move: the closure's misfit went into it.
  EXPECT_GT(LargestDifference(grown.experiences(), before.experiences()), 0.5);
}

// Least-squares weights: an odometry link by 1 / its length (at most 1 / 5 cm), a closure as a
// link of least_squares_closure_m; 0 weighs every link alike.
TEST(ExperienceMapTest, LinksWeighByHowFarTheyCanBeTrusted) {
  for (const double closure_m : {0.0, 0.1}) {
    ExperienceMapOptions options;
    options.least_squares_closure_m = closure_m;
    const ExperienceMap map(options, PoseCellGrid{});
    ExperienceLink odometry, hover, closure;
    odometry.distance_m = 0.5;
    hover.distance_m = 0.001;
    closure.distance_m = 0.5;
    closure.loop_closure = true;
    EXPECT_DOUBLE_EQ(map.LinkWeight(odometry), closure_m > 0 ? 2.0 : 1.0);
    EXPECT_DOUBLE_EQ(map.LinkWeight(hover), closure_m > 0 ? 20.0 : 1.0);
    EXPECT_DOUBLE_EQ(map.LinkWeight(closure), closure_m > 0 ? 10.0 : 1.0);
  }
}

// On the drifted square the closing link, weighed as a 0.1 m link against 1 m odometry links,
// keeps much less of the loop's misfit than when every link weighs alike (its share of the 1 rad
// of drift: measured 0.026 rad alike, 0.0027 rad weighed).
TEST(ExperienceMapTest, AClosureWeighedAsPreciseKeepsLessOfTheMisfit) {
  double left[2] = {0, 0};
  for (const int weighed : {0, 1}) {
    const Square sq;
    ExperienceMapOptions options;
    options.gate.closure_gate_m = 0;
    options.least_squares_iterations = 10;
    options.least_squares_closure_m = weighed ? 0.1 : 0.0;
    ExperienceMap map(options, PoseCellGrid{});
    for (int i = 0; i <= 40; ++i) map.Step(Drifted(sq.motion[i]), i % 40, Cells(sq.truth[i]));
    const ExperienceLink& closing = map.links().back();
    ASSERT_TRUE(closing.loop_closure);
    const Motion now = Between(map.experiences()[closing.from].pose, map.experiences()[closing.to].pose);
    const Motion said = LinkStep(closing);
    // The drift is a turn per step, so the misfit left on a link is in its heading.
    left[weighed] = std::abs(WrapAngle(now.yaw_rad - said.yaw_rad));
  }
  EXPECT_GT(left[0], 0.01);
  EXPECT_LT(left[1], 0.5 * left[0]) << "weighed alike: " << left[0] << " rad; as 0.1 m: " << left[1] << " rad";
}

// Back on an experience it is already linked to (no new link, no closure): the platform's map
// pose must not jump to that experience; only the experience it is reckoned from changes.
TEST(ExperienceMapTest, MovingOntoALinkedExperienceKeepsThePose) {
  ExperienceMap map(RatSlamExperiences(), PoseCellGrid{});
  map.Step({}, 0, Cells({}));                                             // A at the origin, view 0
  map.Step({1.0, 0, 0}, 1, Cells({1.0, 0, 0}));                           // B, 1 m on, view 1 (linked A -> B)
  const ExperienceStep s = map.Step({0.5, 0, 0}, 0, Cells({0.3, 0, 0}));  // view 0 again, near A's cells
  EXPECT_EQ(s.experience, 0);
  EXPECT_FALSE(s.loop_closure);
  EXPECT_FALSE(s.created);
  EXPECT_NEAR(map.pose().x, 1.5, 1e-12) << "the odometry says 1.5 m; A is at 0";
  map.Step({0.5, 0, 0}, 0, Cells({0.8, 0, 0}));
  EXPECT_NEAR(map.pose().x, 2.0, 1e-12);
}

// Seeing a view again a few frames later (here after 0.6 m and an 11 degree turn) closes no loop:
// RatSLAM would link back and tell relaxation that the turn never happened. With
// closure_min_loop_m it makes a new experience instead.
TEST(ExperienceMapTest, ShortLoopsAreNoClosures) {
  for (const double min_loop : {0.0, 3.0}) {
    ExperienceMapOptions options;
    options.closure_min_loop_m = min_loop;
    ExperienceMap map(options, PoseCellGrid{});
    map.Step({}, 0, Cells({}));
    map.Step({0.3, 0, 0.1}, 1, Cells({0.3, 0, 0.1}));
    map.Step({0.3, 0, 0.1}, 2, Cells({0.6, 0.03, 0.2}));
    const ExperienceStep s = map.Step({0, 0, 0}, 0, Cells({0.6, 0.03, 0.2}));
    EXPECT_EQ(s.loop_closure, min_loop == 0) << min_loop;
    EXPECT_EQ(s.created, min_loop > 0) << min_loop;
    EXPECT_FALSE(s.refused_closure) << min_loop;
  }
}

// A map with a 1 m gate growing by 0.2 m per metre flown beyond it, needing 3 agreeing candidates
// through a turn of `turn_deg` (chained through the candidates of `window_m` metres of flight),
// that has flown the first lap of the square with drifted odometry.
ExperienceMap AfterADriftedLap(const Square& sq, double turn_deg, double window_m = 0) {
  ExperienceMapOptions options;
  options.gate.closure_sequence_window_m = window_m;
  options.gate.closure_gate_m = 1.0;
  options.gate.closure_gate_per_m = 0.2;
  options.gate.closure_sequence = 3;
  options.gate.closure_sequence_turn_deg = turn_deg;
  ExperienceMap map(options, PoseCellGrid{});
  for (int i = 0; i < 40; ++i) map.Step(Drifted(sq.motion[i]), i, Cells(sq.truth[i]));
  return map;
}

// Beyond closure_gate_m (the drifted square ends > 5 m from its start) a closure inside the wider
// gate needs closure_sequence candidates in a row that step through the map as odometry steps:
// flying the second lap as the first, the third candidate closes; flying it at twice the speed
// odometry had on the first lap (the matched experiences 1 m apart, odometry 2.1 m), none does.
TEST(ExperienceMapTest, SequenceOfClosuresMustAgreeWithOdometry) {
  const Square sq;
  for (const double speed : {1.0, 2.0}) {
    ExperienceMap map = AfterADriftedLap(sq, 0);
    std::vector<ExperienceStep> lap;
    for (int i = 0; i < 3; ++i) {
      Motion m = Drifted(sq.motion[i == 0 ? 40 : i]);
      if (i > 0) m.forward_m *= speed;
      lap.push_back(map.Step(m, i, Cells(sq.truth[i])));
    }
    for (int i = 0; i < 3; ++i) {
      const bool closes = speed == 1.0 && i == 2;
      EXPECT_EQ(lap[i].loop_closure, closes) << speed << " " << i;
      EXPECT_EQ(lap[i].refused_closure, !closes) << speed << " " << i;
    }
  }
}

// Look-alike aisles agree with each other along their length; through the turn at their end they
// part. With closure_sequence_turn_deg the agreeing candidates must span a turn: flying the second
// lap of the drifted square, the three candidates along its first side (2 degrees of drift) close
// nothing, and the first closure comes once they span its first corner.
TEST(ExperienceMapTest, ASequenceMayHaveToSpanATurn) {
  const Square sq;
  for (const double turn_deg : {0.0, 45.0}) {
    ExperienceMap map = AfterADriftedLap(sq, turn_deg);
    int first_closure = -1;
    for (int i = 0; i <= 12 && first_closure < 0; ++i) {
      if (map.Step(Drifted(sq.motion[i == 0 ? 40 : i]), i, Cells(sq.truth[i])).loop_closure) first_closure = i;
    }
    EXPECT_EQ(first_closure, turn_deg > 0 ? 10 : 2) << turn_deg;
  }
}

// A look-alike seen on the way (at step 9 of the second lap, the view and pose cells of the far
// side's experience 28) sits between the candidates that lead into the first corner. Three
// candidates in a row then never agree before the second side, where they span no turn; a chain
// through the candidates of the last 5 m passes over the look-alike and closes at the corner.
TEST(ExperienceMapTest, AChainOfCandidatesPassesOverALookAlike) {
  const Square sq;
  for (const double window_m : {0.0, 5.0}) {
    ExperienceMap map = AfterADriftedLap(sq, 45, window_m);
    int first_closure = -1;
    for (int i = 0; i <= 12 && first_closure < 0; ++i) {
      const int place = i == 9 ? 28 : i;
      const ExperienceStep s = map.Step(Drifted(sq.motion[i == 0 ? 40 : i]), place, Cells(sq.truth[place]));
      if (i == 9) {
        EXPECT_TRUE(s.refused_closure) << "the look-alike is a candidate, refused";
      }
      if (s.loop_closure) first_closure = i;
    }
    EXPECT_EQ(first_closure, window_m > 0 ? 10 : -1) << window_m;
  }
}

}  // namespace
}  // namespace lslam
