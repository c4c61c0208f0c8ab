// The odometry gate on loop closures (not in OpenRatSLAM): may the platform, where odometry puts
// it on the map, be at the experience its view and pose cells recall? A closure onto an
// experience within closure_gate_m of that pose (and facing within closure_gate_yaw_deg of it) is
// accepted. Up to closure_gate_m + closure_gate_per_m x the distance flown since the last accepted
// closure (drift grows with distance), it is accepted only when the last closure_sequence
// candidates agree with odometry: each step from one matched experience to the next is the step
// odometry flew between the two frames, within closure_sequence_m (1 = one frame is enough), and
// their headings in odometry span at least closure_sequence_turn_deg (0: any): look-alike aisles
// agree with each other along their length, not through the turn at their ends.
// With closure_sequence_window_m, the sequence is a chain through the candidates of that many
// metres of flight (at least the last closure_sequence): from the newest back, a candidate joins
// when its step to the chain's oldest member agrees, and one that does not (a look-alike seen on
// the way, a candidate of the neighbouring aisle) is passed over instead of breaking the chain. A
// turn takes tens of frames, so three candidates in a row rarely span one.
// The default's 10 m per metre bounds nothing past the first few centimetres flown: the chain
// alone decides, however far odometry has drifted (true candidates on the drift tuning flights
// lay up to 19 m from where odometry put the platform). 0 for closure_gate_m turns the gate off.
// The defaults were chosen by tools/experiments/tune.sh on the tuning flights (docs/RESULTS.md).
#pragma once

#include <cstddef>
#include <vector>

#include "latentslam/slam/experience_graph.h"
#include "latentslam/slam/motion.h"
#include "latentslam/util/config.h"

namespace lslam {

struct ClosureGateOptions {
  double closure_gate_m = 1.0;
  double closure_gate_per_m = 10.0;
  double closure_gate_yaw_deg = 180.0;
  int closure_sequence = 3;
  double closure_sequence_m = 0.5;
  double closure_sequence_turn_deg = 90.0;
  double closure_sequence_window_m = 10.0;
};

template <class V>
void VisitFields(V& v, ClosureGateOptions& o) {
  v("closure_gate_m", o.closure_gate_m, config::Between(0, 1000));
  v("closure_gate_per_m", o.closure_gate_per_m, config::Between(0, 10));
  v("closure_gate_yaw_deg", o.closure_gate_yaw_deg, config::Between(0, 180));
  v("closure_sequence", o.closure_sequence, config::Between(1, 1000));
  v("closure_sequence_m", o.closure_sequence_m, config::Between(0, 1000));
  v("closure_sequence_turn_deg", o.closure_sequence_turn_deg, config::Between(0, 180));
  v("closure_sequence_window_m", o.closure_sequence_window_m, config::Between(0, 1000));
}

class ClosureGate {
 public:
  explicit ClosureGate(const ClosureGateOptions& options) : options_(options) {}

  // Each frame's odometry (this session's, never corrected by closures).
  void Fly(const Motion& motion);
  // May the platform, at map pose `here`, be at experience `to` of `experiences`? Records `to` as
  // a candidate (with the odometry and the distance flown now). Always true with the gate off.
  bool Plausible(int to, const Pose2& here, const std::vector<Experience>& experiences);
  // A closure was accepted: drift counts from here again and the candidates are spent.
  void Accepted();
  // Forgets the candidates and the drift (a restored map starts a new session).
  void Reset();

  // Candidates kept now (tests and the bound below).
  size_t candidates() const { return candidates_.size(); }
  static constexpr size_t kMaxCandidates = 64;  // bounds the chain search while hovering

 private:
  // Is there a chain of closure_sequence candidates, ending at the newest, that steps through the
  // map as odometry stepped, through a turn of closure_sequence_turn_deg?
  bool SequenceAgrees(const std::vector<Experience>& experiences) const;

  ClosureGateOptions options_;
  Pose2 odometry_;
  double flown_m_ = 0;
  double flown_since_closure_m_ = 0;
  // Recent candidates (oldest first: the last closure_sequence, and those of the last
  // closure_sequence_window_m metres, at most kMaxCandidates): the experience matched, where
  // odometry was then and how far the platform had flown.
  struct Candidate {
    int experience;
    Pose2 odometry;
    double flown_m;
  };
  std::vector<Candidate> candidates_;
};

}  // namespace lslam
