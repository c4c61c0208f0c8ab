#include "latentslam/slam/closure_gate.h"

#include <gtest/gtest.h>

#include <vector>

namespace lslam {
namespace {

std::vector<Experience> At(const std::vector<Pose2>& poses) {
  std::vector<Experience> out;
  for (const Pose2& p : poses) {
    Experience e;
    e.pose = p;
    out.push_back(e);
  }
  return out;
}

TEST(ClosureGateTest, OffItAcceptsEverythingAndKeepsNoCandidates) {
  ClosureGateOptions options;
  options.closure_gate_m = 0;
  ClosureGate gate(options);
  const auto experiences = At({{100, 0, 0}});
  EXPECT_TRUE(gate.Plausible(0, Pose2{}, experiences));
  EXPECT_EQ(gate.candidates(), 0u);
}

// Within closure_gate_m of where odometry puts the platform, one candidate is enough; facing the
// other way it is refused by the heading gate; beyond the wide gate (closure_gate_m + per_m x
// the distance flown since the last closure) it is refused whatever the sequence says.
TEST(ClosureGateTest, NearTheOdometryPoseOneCandidateIsEnough) {
  ClosureGateOptions options;
  options.closure_gate_m = 1.0;
  options.closure_gate_per_m = 0.1;
  options.closure_gate_yaw_deg = 45;
  options.closure_sequence = 1;
  options.closure_sequence_turn_deg = 0;
  ClosureGate gate(options);
  gate.Fly({10.0, 0, 0});  // 10 m flown: the wide gate is 2 m
  const auto experiences = At({{0.8, 0, 0}, {0.5, 0, kPi}, {1.9, 0, 0}, {2.1, 0, 0}});
  EXPECT_TRUE(gate.Plausible(0, Pose2{}, experiences));
  EXPECT_FALSE(gate.Plausible(1, Pose2{}, experiences)) << "faces the other way";
  EXPECT_TRUE(gate.Plausible(2, Pose2{}, experiences)) << "inside the wide gate, a sequence of one";
  EXPECT_FALSE(gate.Plausible(3, Pose2{}, experiences)) << "beyond the wide gate";
  gate.Accepted();
  EXPECT_EQ(gate.candidates(), 0u);
  EXPECT_FALSE(gate.Plausible(2, Pose2{}, experiences)) << "drift counts from the accepted closure again";
}

// Beyond closure_gate_m a closure needs closure_sequence candidates whose steps through the map
// are the steps odometry flew: matched experiences 1 m apart, flown 1 m apart, agree; flown 2 m
// apart they do not.
TEST(ClosureGateTest, FarFromOdometryTheCandidatesMustStepAsOdometryStepped) {
  for (const double stride : {1.0, 2.0}) {
    ClosureGateOptions options;
    options.closure_gate_m = 0.5;
    options.closure_sequence = 3;
    options.closure_sequence_turn_deg = 0;
    ClosureGate gate(options);
    const auto experiences = At({{5, 0, 0}, {6, 0, 0}, {7, 0, 0}});
    bool accepted = false;
    for (int i = 0; i < 3; ++i) {
      if (i > 0) gate.Fly({stride, 0, 0});
      accepted = gate.Plausible(i, Pose2{stride * i, 0, 0}, experiences);
      if (i < 2) {
        EXPECT_FALSE(accepted) << "candidate " << i;
      }
    }
    EXPECT_EQ(accepted, stride == 1.0) << "stride " << stride;
  }
}

// Hovering in front of a look-alike adds a candidate every frame without flying: the list stays
// at kMaxCandidates.
TEST(ClosureGateTest, CandidatesStayBoundedWhileHovering) {
  ClosureGate gate(ClosureGateOptions{});
  const auto experiences = At({{50, 0, 0}});
  for (int i = 0; i < 1000; ++i) EXPECT_FALSE(gate.Plausible(0, Pose2{}, experiences));
  EXPECT_EQ(gate.candidates(), ClosureGate::kMaxCandidates);
}

}  // namespace
}  // namespace lslam
