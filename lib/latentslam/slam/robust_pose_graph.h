// The experience map's least-squares fit with Ceres (Agarwal et al., Ceres Solver): the same SE(2)
// pose graph as pose_graph.h (which stays the reference it is tested against), where a link may
// have a robust loss. A closure link with `robust_m` > 0 counts its disagreement as a square up
// to about robust_m metres and, beyond, grows only with its logarithm (Cauchy's loss,
// rho(s) = a^2 log(1 + s / a^2) of the weighted squared residual s, a^2 = weight x robust_m^2):
// a closure that the rest of the graph contradicts pulls the map by little instead of bending it
// (Sunderhauf & Protzel 2012 and Agarwal et al. 2013 make the same case with switchable
// constraints and dynamic covariance scaling).
#pragma once

#include <vector>

#include "latentslam/slam/motion.h"
#include "latentslam/slam/pose_graph.h"

namespace lslam {

// Moves `poses` to the robust least-squares fit of `links` (Levenberg-Marquardt, sparse Cholesky,
// one thread), up to `iterations` iterations, warm-started from the poses given. Poses below
// `fixed` (at least the first) stay put; `yaw_weight_m` as in OptimisePoseGraph. Returns the
// iterations run.
int OptimisePoseGraphRobust(std::vector<Pose2>& poses, const std::vector<PoseGraphLink>& links, int iterations,
                            int fixed = 1, double yaw_weight_m = 1.0);

}  // namespace lslam
