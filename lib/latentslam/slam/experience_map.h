// RatSLAM's experience map: a graph of experiences (a pose-cell position and a view cell, placed
// at a map pose) joined by links that carry the odometry between them. When a known
// (view cell, pose-cell position) pair recurs the map links back to it, closing a loop, and
// relaxes the graph so the map poses agree with the links (OpenRatSLAM, Ball et al. 2013).
//
// Experiences and links live in two contiguous vectors; the per-experience and per-view-cell
// lists are threaded through them by index, so a frame allocates nothing beyond their growth
// (but for a closing frame's least-squares solve, which builds its sparse system).
#pragma once

#include <cmath>
#include <vector>

#include "latentslam/slam/motion.h"
#include "latentslam/slam/pose_graph.h"
#include "latentslam/slam/pose_cell_position.h"
#include "latentslam/util/config.h"

namespace lslam {

struct ExperienceMapOptions {
  double delta_pc_threshold = 2.0;
  double correction = 0.5;
  int relaxation_loops = 10;
  // RatSLAM's relaxation (with least_squares_iterations 0): OpenRatSLAM relaxes every frame
  // (once the graph has a loop); false relaxes only on the frames that close a loop.
  bool relax_every_frame = true;
  // Above 0, a frame that closes a loop solves the whole graph by least squares instead (up to
  // this many Gauss-Newton iterations, pose_graph.h), and no other frame relaxes: a new
  // experience made from odometry agrees with its link already.
  int least_squares_iterations = 10;
  // The links' weights in that fit. Odometry drifts with the distance flown, so an odometry link
  // weighs 1 / its length in metres (at most 1 / kShortestLink): a correction goes into the long
  // stretches of flight, not into the many short links a turn makes. A closure says the platform
  // is at the old experience, which a view tells to about a tenth of a metre (accepted closures
  // on the tuning flights: a median 0.11 m off): it weighs as an odometry link of
  // least_squares_closure_m. 0 weighs every link alike.
  double least_squares_closure_m = 0.1;
  static constexpr double kShortestLink = 0.05;
  // Odometry gate on loop closures (not in OpenRatSLAM). A closure to an experience the current
  // one is not yet linked to is accepted when that experience's map pose lies within
  // closure_gate_m of the pose odometry gives and faces within closure_gate_yaw_deg of it. Up to
  // closure_gate_m + closure_gate_per_m x the distance flown since the last accepted closure
  // (drift grows with distance), it is accepted only when the last closure_sequence candidate
  // closures agree with odometry: each step from one matched experience to the next is the step
  // odometry flew between the two frames, within closure_sequence_m (1 = one frame is enough),
  // and whose headings in odometry span at least closure_sequence_turn_deg (0: any): look-alike
  // aisles agree with each other along their length, not through the turn at their ends.
  // With closure_sequence_window_m, the sequence is a chain through the candidates of that many
  // metres of flight (at least the last closure_sequence): from the newest back, a candidate joins
  // when its step to the chain's oldest member agrees, and one that does not (a look-alike seen
  // on the way, a candidate of the neighbouring aisle) is passed over instead of breaking the
  // chain. A turn takes tens of frames, so three candidates in a row rarely span one.
  // The default's 10 m per metre bounds nothing past the first few centimetres flown: the chain
  // alone decides, however far odometry has drifted (true candidates on the drift tuning flights
  // lay up to 19 m from where odometry put the platform).
  // A refused closure makes a new experience instead. 0 for closure_gate_m turns the gate off.
  // Closures onto experiences of a map restored with --load-map are not gated.
  double closure_gate_m = 1.0;
  double closure_gate_per_m = 10.0;
  double closure_gate_yaw_deg = 180.0;
  int closure_sequence = 3;
  double closure_sequence_m = 0.5;
  double closure_sequence_turn_deg = 90.0;
  double closure_sequence_window_m = 10.0;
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
  v("closure_gate_m", o.closure_gate_m, config::Between(0, 1000));
  v("closure_gate_per_m", o.closure_gate_per_m, config::Between(0, 10));
  v("closure_gate_yaw_deg", o.closure_gate_yaw_deg, config::Between(0, 180));
  v("closure_sequence", o.closure_sequence, config::Between(1, 1000));
  v("closure_sequence_m", o.closure_sequence_m, config::Between(0, 1000));
  v("closure_sequence_turn_deg", o.closure_sequence_turn_deg, config::Between(0, 180));
  v("closure_sequence_window_m", o.closure_sequence_window_m, config::Between(0, 1000));
  v("closure_min_loop_m", o.closure_min_loop_m, config::Between(0, 1000));
}

struct Experience {
  PoseCellPosition pose_cells;   // where the pose-cell peak was when it was made
  int view_cell = -1;
  Pose2 pose;                    // map pose, moved by relaxation
  // Intrusive lists (indices, -1 ends): links out of / into this experience, and the next
  // experience of the same view cell.
  int first_link_out = -1;
  int first_link_in = -1;
  int next_of_view = -1;
};

// Odometry from one experience to another, in the frame of `from` (OpenRatSLAM's d, heading,
// facing): `to` lies `distance_m` away in direction `heading_rad` and faces `facing_rad`.
struct ExperienceLink {
  int from = -1;
  int to = -1;
  double distance_m = 0;
  double heading_rad = 0;
  double facing_rad = 0;
  bool loop_closure = false;  // made by a loop closure, not by flying from `from` to `to`
  int next_out = -1;   // next link out of `from`
  int next_in = -1;    // next link into `to`
};

// The link's odometry as a motion in the frame of `from` (forward, left, turn).
inline Motion LinkStep(const ExperienceLink& l) {
  return {l.distance_m * std::cos(l.heading_rad), l.distance_m * std::sin(l.heading_rad), l.facing_rad};
}

// What one frame did to the map.
struct ExperienceStep {
  int experience = -1;        // the current experience after this frame
  bool created = false;       // it was made this frame
  bool loop_closure = false;  // a link to an older experience was added (and the map relaxed)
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
  // `iterations` Gauss-Newton steps.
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
  // The odometry gate: may the platform, now at pose(), be at experience `to`? Records `to` as a
  // closure candidate.
  bool Plausible(int to);
  // Is there a chain of closure_sequence candidates, ending at the newest, that steps through the
  // map as odometry stepped, through a turn of closure_sequence_turn_deg?
  bool SequenceAgrees() const;

  ExperienceMapOptions options_;
  int dim_xy_ = 0;
  int dim_th_ = 0;
  std::vector<Experience> experiences_;
  std::vector<ExperienceLink> links_;
  std::vector<int> first_of_view_;   // view cell id -> its first experience, -1 if none
  int current_ = -1;
  int last_view_ = -1;
  Pose2 since_current_;               // odometry since current_, in its frame
  bool has_loop_ = false;
  double flown_m_ = 0;                // distance flown in this session
  double flown_since_closure_m_ = 0;
  std::vector<double> made_at_m_;     // per experience: flown_m_ when it was made
  Pose2 odometry_;                    // this session's odometry alone, never corrected
  // Recent closure candidates (oldest first: the last closure_sequence, and those of the last
  // closure_sequence_window_m metres, at most kMaxCandidates): the experience matched, where
  // odometry was then and how far the platform had flown. Cleared by an accepted closure.
  struct Candidate {
    int experience;
    Pose2 odometry;
    double flown_m;
  };
  static constexpr size_t kMaxCandidates = 64;  // bounds the chain search while hovering
  std::vector<Candidate> candidates_;
  // SolveLeastSquares's copies of the graph, kept to reuse their memory.
  std::vector<Pose2> poses_;
  std::vector<PoseGraphLink> graph_;
  // Experiences restored from a saved map (ids below this): this session's odometry did not place
  // them, so closures onto them are not gated (relocalisation stays RatSLAM's).
  int restored_ = 0;
};

}  // namespace lslam
