// The config of lslam-eval: when a view-cell match counts as a true loop closure.
#pragma once

#include <string>

#include "latentslam/util/alignment.h"
#include "latentslam/util/config.h"

namespace lslam {

inline const config::Names<Alignment> kAlignmentNames = {{Alignment::kRigid, "rigid"},
                                                         {Alignment::kSimilarity, "similarity"}};

struct EvalOptions {
  double match_radius_m = 1.0;      // ground-truth distance for a true match
  double match_heading_deg = 45.0;  // and heading difference
  double exclude_recent_s = 10.0;   // a revisit must be at least this long after the last visit
  double far_merge_m = 2.0;         // a false match between places farther apart than this is a
                                    // merge of different places (in the lab: another aisle)
  // How maps and dead reckoning are put onto the ground truth before their error is taken
  // (util/alignment.h): rigid, or similarity (also scaled; lets a shapeless map look fine).
  Alignment alignment = Alignment::kRigid;
  // Only frames stamped in [queries_from_s, queries_to_s) are scored as queries (revisits and
  // matches); the others are still places a query can revisit. Splits one recording into a
  // tuning and an evaluation part (tools/experiments/real.sh).
  double queries_from_s = 0;
  double queries_to_s = 1e9;
};

template <class V>
void VisitFields(V& v, EvalOptions& c) {
  v("match_radius_m", c.match_radius_m, config::Between(0, 1000));
  v("match_heading_deg", c.match_heading_deg, config::Between(0, 180));
  v("exclude_recent_s", c.exclude_recent_s, config::Between(0, 1e6));
  v("far_merge_m", c.far_merge_m, config::Between(0, 1000));
  v("alignment", c.alignment, kAlignmentNames);
  v("queries_from_s", c.queries_from_s, config::Between(0, 1e9));
  v("queries_to_s", c.queries_to_s, config::Between(0, 1e9));
}

}  // namespace lslam
