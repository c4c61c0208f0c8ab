// Least-squares relaxation of the experience map: Gauss-Newton over every experience's map pose,
// minimising the weighted squared disagreement of each link with the motion it carries (the
// SE(2) pose graph of Grisetti et al. 2010, "A tutorial on graph-based SLAM"). RatSLAM's own relaxation
// (ExperienceMap::Relax) nudges the two ends of one link at a time, so a correction travels one
// link per pass: round a loop of hundreds of experiences it needs thousands of passes. Solving
// the whole graph at once spreads a closure's correction round the loop in a few iterations.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "latentslam/slam/block_cholesky.h"
#include "latentslam/slam/motion.h"

namespace lslam {

// A link of the graph: `to` seen from `from` lies at `step` (in `from`'s frame); its squared
// disagreement counts `weight` times. `robust_m` > 0 gives it a robust loss in
// OptimisePoseGraphRobust (robust_pose_graph.h); OptimisePoseGraph counts every link as squares.
struct PoseGraphLink {
  int from = -1;
  int to = -1;
  Motion step;
  double weight = 1.0;
  double robust_m = 0;
};

// Gauss-Newton over a pose graph, keeping its buffers from one solve to the next (a map solves
// on every loop closure). Each solve orders the free poses once, by approximate minimum degree
// over the poses' graph (Amestoy, Davis and Duff 1996), so that a closure's fill stays near it,
// and factorises the normal equations as 3x3 blocks in that order (block_cholesky.h); every
// iteration adds each link's blocks straight into place. After a step that moved no pose by more
// than 5 cm (or 0.05 rad) the next iteration keeps the last factor and takes only a new gradient
// (a chord step): most closures converge in 2-3 iterations, the last ones small.
class PoseGraphSolver {
 public:
  // Moves `poses` to the least-squares fit of `links`, up to `iterations` Gauss-Newton steps (it
  // stops once a step moves no pose by more than 1 mm / 0.001 rad). Poses below `fixed` (at least
  // the first) stay where they are: they anchor the map's frame. A yaw error of 1 rad weighs as
  // much as a position error of `yaw_weight_m` metres. Returns the iterations run.
  int Optimise(std::vector<Pose2>& poses, const std::vector<PoseGraphLink>& links, int iterations, int fixed = 1,
               double yaw_weight_m = 1.0);

 private:
  // For `links` over poses fixed..n-1: each free pose's place in the elimination order, the
  // normal matrix's block pattern by place (a block per place and per pair a link joins) and
  // where each link's blocks are.
  void BuildPattern(const std::vector<PoseGraphLink>& links, int n, int fixed);
  // The index of block (row place, column place) in h_.
  int Block(int row_place, int column_place) const;

  BlockCholesky factor_;
  std::vector<Eigen::Matrix3d> h_;       // the normal matrix's blocks, by column, as neighbours_
  Eigen::VectorXd step_;                 // the gradient's negative, then the step
  Eigen::SparseMatrix<double> pattern_;  // the free poses' graph, for the ordering
  std::vector<int> place_;               // per free pose, its place in the elimination order
  std::vector<int> neighbours_;          // per place, the places it shares a block with, sorted
  std::vector<int> first_neighbour_;     // per place, where its neighbours start (and one past the last)
  std::vector<int> fill_;                // BuildPattern's fill positions
  std::vector<int> diagonal_;            // per place, its diagonal block's index
  // Per link, the index of its blocks (from, from), (from, to), (to, from), (to, to); -1 where an
  // end is held still.
  std::vector<std::array<int, 4>> blocks_;
};

// One solve with a solver of its own (PoseGraphSolver::Optimise).
int OptimisePoseGraph(std::vector<Pose2>& poses, const std::vector<PoseGraphLink>& links, int iterations, int fixed = 1,
                      double yaw_weight_m = 1.0);

}  // namespace lslam
