// Least-squares relaxation of the experience map: Gauss-Newton over every experience's map pose,
// minimising the weighted squared disagreement of each link with the motion it carries (the
// SE(2) pose graph of Grisetti et al. 2010, "A tutorial on graph-based SLAM"). RatSLAM's own relaxation
// (ExperienceMap::Relax) nudges the two ends of one link at a time, so a correction travels one
// link per pass: round a loop of hundreds of experiences it needs thousands of passes. Solving
// the whole graph at once spreads a closure's correction round the loop in a few iterations.
#pragma once

#include <vector>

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

// Moves `poses` to the least-squares fit of `links`, up to `iterations` Gauss-Newton steps (it
// stops once a step moves no pose by more than 1 mm / 0.001 rad). Poses below `fixed` (at least
// the first) stay where they are: they anchor the map's frame. A yaw error of 1 rad weighs as
// much as a position error of `yaw_weight_m` metres. Returns the iterations run.
int OptimisePoseGraph(std::vector<Pose2>& poses, const std::vector<PoseGraphLink>& links, int iterations, int fixed = 1,
                      double yaw_weight_m = 1.0);

}  // namespace lslam
