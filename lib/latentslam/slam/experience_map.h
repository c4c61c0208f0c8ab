// RatSLAM's experience map: a graph of experiences (a pose-cell position and a view cell, placed
// at a map pose) joined by links that carry the odometry between them. When a known
// (view cell, pose-cell position) pair recurs the map links back to it, closing a loop, and
// relaxes the graph so the map poses agree with the links (OpenRatSLAM, Ball et al. 2013).
//
// Experiences and links live in two contiguous vectors; the per-experience and per-view-cell
// lists are threaded through them by index, so a frame allocates nothing beyond their growth
// (but for a closing frame's least-squares solve, which builds its sparse system).
#pragma once

#include <string>
#include <vector>

#include "latentslam/slam/closure_gate.h"
#include "latentslam/slam/experience_graph.h"
#include "latentslam/slam/motion.h"
#include "latentslam/slam/pose_cell_position.h"
#include "latentslam/slam/pose_graph.h"
#include "latentslam/util/config.h"

namespace lslam {

enum class GraphSolver { kGaussNewton, kCeres };
inline const config::Names<GraphSolver> kGraphSolverNames = {{GraphSolver::kGaussNewton, "gauss_newton"},
                                                             {GraphSolver::kCeres, "ceres"}};

struct ExperienceMapOptions {
  double delta_pc_threshold = 2.0;
  double correction = 0.5;
  int relaxation_loops = 10;
  // RatSLAM's relaxation (with least_squares_iterations 0): OpenRatSLAM relaxes every frame
  // (once the graph has a loop); false relaxes only on the frames that close a loop.
  bool relax_every_frame = true;
  // Above 0, a frame that closes a loop solves the whole graph by least squares instead (up to
  // this many iterations of least_squares_solver), and no other frame relaxes: a new experience
  // made from odometry agrees with its link already.
  int least_squares_iterations = 10;
  // The links' weights in that fit. Odometry drifts with the distance flown, so an odometry link
  // weighs 1 / its length in metres (at most 1 / kShortestLink): a correction goes into the long
  // stretches of flight, not into the many short links a turn makes. A closure says the platform
  // is at the old experience, which a view tells to about a tenth of a metre (accepted closures
  // on the tuning flights: a median 0.11 m off): it weighs as an odometry link of
  // least_squares_closure_m. 0 weighs every link alike.
  double least_squares_closure_m = 0.1;
  static constexpr double kShortestLink = 0.05;
  // Which solver fits the graph: gauss_newton (pose_graph.h: squares only, the reference) or
  // ceres (robust_pose_graph.h), where a closure link disagreeing with the rest of the graph by
  // more than about least_squares_closure_loss_m metres counts less and less (Cauchy's loss; 0:
  // squares), so that the solve, not only the gate, turns down a closure the graph contradicts.
  // tools/experiments/tune.sh --back-end's pick (Ceres at 0.3 m, following the platform past 1 m
  // or 30 degrees, the chain through 45 degrees) failed its held-out look, so the defaults stay
  // those of the fourth session (docs/RESULTS.md, ninth session).
  GraphSolver least_squares_solver = GraphSolver::kGaussNewton;
  double least_squares_closure_loss_m = 0;
  // Above 0, a closure's solve moves at first only this many experiences, those nearest the
  // closing link (graph_window.h), and holds the rest still: its cost is bounded by the window
  // instead of growing with the map. 0 solves the whole graph. Off by default: on a map of
  // many laps of one route every closure's correction reaches the whole graph, and the windows
  // before it only add to the whole solve's cost (docs/BENCHMARKS.md, "A window that grows").
  int least_squares_window = 0;
  // Above 0, the window grows until a larger one no longer changes its solve: the solve is done
  // again, from there, in a window twice as large, while that moves an experience of the smaller
  // window by more than this (metres, or radians of heading; the solver's own step tolerance is
  // 0.001), up to the whole graph (solved as such once the window would hold more than half). A
  // closure's pull then reaches as far as it moves the map (a long drifted loop: round all of
  // it), and no farther. 0 keeps the window at its size.
  double least_squares_window_settle_m = 0.001;
  // Experiences follow the platform: a new experience (linked by odometry) once the odometry since
  // the current one exceeds new_experience_m metres or new_experience_deg degrees of turn, so every
  // stretch flown has nodes even while the view and the pose cells recall one old experience (as
  // after a closure). 0 turns each off (RatSLAM: only a new view or pose-cell place makes one).
  double new_experience_m = 0;
  double new_experience_deg = 0;
  // The odometry gate on loop closures (closure_gate.h). A refused closure makes a new experience
  // instead. Closures onto experiences of a map restored with --load-map are not gated.
  ClosureGateOptions gate;
  // A closure onto an experience made less than this many metres of flight ago closes no loop
  // (hovering, turning on the spot, a view seen again a few frames later): its link would only
  // say that the last few frames of odometry did not happen, so it is refused. 0 turns it off.
  double closure_min_loop_m = 3.0;
  // The defaults were chosen by tools/experiments/tune.sh on the tuning flights (docs/RESULTS.md).
};

template <class V>
void VisitFields(V& v, ExperienceMapOptions& o) {
  v("delta_pc_threshold", o.delta_pc_threshold, config::Between(0, 1000));
  v("correction", o.correction, config::Between(0, 1));
  v("relaxation_loops", o.relaxation_loops, config::Between(0, 10000));
  v("relax_every_frame", o.relax_every_frame);
  v("least_squares_iterations", o.least_squares_iterations, config::Between(0, 1000));
  v("least_squares_closure_m", o.least_squares_closure_m, config::Between(0, 100));
  v("least_squares_solver", o.least_squares_solver, kGraphSolverNames);
  v("least_squares_closure_loss_m", o.least_squares_closure_loss_m, config::Between(0, 100));
  v("least_squares_window", o.least_squares_window, config::Between(0, 100000000));
  v("least_squares_window_settle_m", o.least_squares_window_settle_m, config::Between(0, 100));
  v("new_experience_m", o.new_experience_m, config::Between(0, 1000));
  v("new_experience_deg", o.new_experience_deg, config::Between(0, 360));
  VisitFields(v, o.gate);  // its keys sit beside these (experience_map.closure_gate_m, ...)
  v("closure_min_loop_m", o.closure_min_loop_m, config::Between(0, 1000));
}

// What one frame did to the map.
struct ExperienceStep {
  int experience = -1;           // the current experience after this frame
  bool created = false;          // it was made this frame
  bool loop_closure = false;     // a link to an older experience was added (and the map relaxed)
  bool refused_closure = false;  // a closure the odometry gate refused (a new experience instead)
};

class ExperienceMap {
 public:
  // `grid` gives the pose-cell grid's size for wrapped pose-cell distances.
  ExperienceMap(const ExperienceMapOptions& options, const PoseCellGrid& grid);

  // One frame: `motion` since the last frame, this frame's view cell (-1 = none) and the
  // pose-cell peak after this frame. The first frame with a view cell makes the first
  // experience, at the map origin.
  ExperienceStep Step(const Motion& motion, int view_cell, const PoseCellPosition& peak);

  // `loops` passes of relaxation over every link (OpenRatSLAM's iterate).
  void Relax(int loops);
  // The least-squares fit of every experience's pose to the links (the first stays put), up to
  // `iterations` iterations of least_squares_solver; with least_squares_window, of the window
  // round the newest link (a closing frame's closure) only, grown while it does not settle.
  void SolveLeastSquares(int iterations);
  // The weight of `link` in that fit (least_squares_closure_m).
  double LinkWeight(const ExperienceLink& link) const;

  // Continues from a saved map (--load-map): its experiences (pose, view cell, pose-cell
  // position) and links (from, to, distance, heading, facing). There is no current experience
  // until the next frame; the saved experiences are found again through their view cells.
  // Throws std::invalid_argument when a link or view cell refers outside the lists.
  void Restore(const std::vector<Experience>& experiences, const std::vector<ExperienceLink>& links);

  const std::vector<Experience>& experiences() const { return experiences_; }
  const std::vector<ExperienceLink>& links() const { return links_; }
  int current() const { return current_; }
  // The map pose of the platform now: the current experience plus the odometry since.
  Pose2 pose() const;
  // The odometry since the current experience, in its frame (x forward, y left, yaw).
  const Pose2& since_current() const { return since_current_; }

 private:
  int Create(int view_cell, const PoseCellPosition& peak);
  // Adds a link current_ -> to from the odometry since current_; false if the two were linked.
  bool Link(int to);
  bool Linked(int a, int b) const;
  // Has the platform flown past new_experience_m or new_experience_deg since current_?
  bool LeftCurrent() const;
  // SolveLeastSquares over every experience, or over a window of `window` round the newest link;
  // the latter returns the most it moved an experience of inner_ (m, or rad of heading), then
  // makes its own free experiences inner_.
  void SolveWhole(int iterations);
  double SolveWindow(int window, int iterations);
  // Adds `link` to graph_ between the solve's poses `from` and `to`.
  void AddToSolve(const ExperienceLink& link, int from, int to);
  // Fits poses_ to graph_ with least_squares_solver, poses below `fixed` held still.
  void Fit(int iterations, int fixed);
  // Adds experience e, outside a windowed solve's window and linked into it, as held still.
  void AddBoundary(int e);

  ExperienceMapOptions options_;
  int dim_xy_ = 0;
  int dim_th_ = 0;
  std::vector<Experience> experiences_;
  std::vector<ExperienceLink> links_;
  std::vector<int> first_of_view_;  // view cell id -> its first experience, -1 if none
  int current_ = -1;
  int last_view_ = -1;
  Pose2 since_current_;  // odometry since current_, in its frame
  bool has_loop_ = false;
  double flown_m_ = 0;             // distance flown in this session
  std::vector<double> made_at_m_;  // per experience: flown_m_ when it was made
  ClosureGate gate_;
  // SolveLeastSquares's copies of the graph, kept to reuse their memory.
  std::vector<Pose2> poses_;
  std::vector<PoseGraphLink> graph_;
  PoseGraphSolver solver_;
  // A windowed solve's experiences (held still first, then free), each experience's place among
  // them (-1: outside the window; all -1 between solves) and the previous window's free ones.
  std::vector<int> solve_ids_;
  std::vector<int> local_;
  std::vector<int> inner_;
  // Experiences restored from a saved map (ids below this): this session's odometry did not place
  // them, so closures onto them are not gated (relocalisation stays RatSLAM's).
  int restored_ = 0;
};

}  // namespace lslam
