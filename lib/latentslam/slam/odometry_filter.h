// Turns an absolute pose estimate (a flight controller's EKF: x, y, yaw per frame) into
// per-frame body-frame motion, without passing on its failures: when tracking is lost the
// estimate jumps back to the origin (a reset), and now and then it jumps somewhere implausible.
// Such frames are bridged, with no motion or with a motion the caller predicts (from the
// commands), instead of teleporting the pose cells and the map.
#pragma once

#include "latentslam/slam/motion.h"
#include "latentslam/util/config.h"

namespace lslam {

// What stands in for the odometry over a tracking reset: no motion (still), or the motion the
// commands predict (actions: action_motion_model.h).
enum class OdometryBridge { kStill, kActions };
inline const config::Names<OdometryBridge> kOdometryBridgeNames = {{OdometryBridge::kStill, "still"},
                                                                   {OdometryBridge::kActions, "actions"}};

struct OdometryOptions {
  // A step longer than this (m) or a jump to within reset_radius of the origin from further
  // away is treated as a tracking reset and bridged rather than integrated.
  double max_step_m = 0.5;
  double reset_radius_m = 0.05;
  OdometryBridge bridge = OdometryBridge::kStill;
};

template <class V>
void VisitFields(V& v, OdometryOptions& o) {
  v("max_step_m", o.max_step_m, config::Between(0, 100));
  v("reset_radius_m", o.reset_radius_m, config::Between(0, 100));
  v("bridge", o.bridge, kOdometryBridgeNames);
}

struct OdometryStep {
  Motion motion;         // this frame's motion, to integrate
  bool bridged = false;  // `motion` is the bridge (still or predicted), not the estimate's
  bool reset = false;    // the estimate jumped back to the origin this frame
  bool jump = false;     // the estimate made an implausible step this frame
};

class OdometryFilter {
 public:
  explicit OdometryFilter(const OdometryOptions& options);

  // One frame's estimate (height dropped). `predicted` is the caller's guess of this frame's
  // motion, used as the bridge when options.bridge is "actions". The first frame gives no motion.
  //
  // A reset is a frame within reset_radius_m of the origin that got there by a step longer
  // than reset_radius_m; the estimate's new frame is adopted from there. A jump is a step
  // longer than max_step_m per frame (0 = no limit): if the estimate comes back, the motion
  // since the last good frame is recovered exactly; if it carries on from where it jumped, the
  // new place is adopted after one bridged frame.
  OdometryStep Step(const Pose2& estimate, const Motion& predicted = {});

 private:
  bool Plausible(const Motion& m, int frames) const;

  OdometryOptions options_;
  bool bridge_actions_ = false;
  bool started_ = false;
  Pose2 anchor_;          // the last estimate taken as good
  Pose2 last_;            // the previous estimate, good or not
  int since_anchor_ = 0;  // frames since anchor_
  Motion bridged_;        // motion handed out since anchor_ (bridges)
};

}  // namespace lslam
