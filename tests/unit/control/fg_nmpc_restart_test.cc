// Algorithm 1 started away from rest, as a governor restarted in flight starts: its first NMPC
// solution passes line 23 before it is applied, like every later one, and the PSC backup says
// whether x(0) is proven safe.
#include "common/config/scenario.h"
#include "common/control/fg_nmpc.h"
#include "tests/unit/control/fig3_world.h"

#include <gtest/gtest.h>

namespace fg::control {
namespace {
using namespace testing;
using Plant = model::PlanarQuadrotor;

// The in-process NMPC, except that its first answer (solved) asks for full thrust and puts the nodes
// ξ(1..N) on the surface of the nearest obstacle: a solver bug or a forged reply that only line 23's
// checks can catch.
class FirstAnswerIntoAnObstacle final : public nmpc::NmpcClient<Model> {
 public:
  FirstAnswerIntoAnObstacle(const nmpc::Ocp<Model>& ocp, const nmpc::SqpSettings& settings,
                            const geometry::ObstacleMap& map)
      : solver_(ocp, settings, map),
        map_(&map),
        full_thrust_(ocp.law().model().continuous().input_upper()(Plant::kThrust)) {}
  nmpc::NmpcReply<Model> solve(const nmpc::NmpcRequest<Model>& request) override {
    nmpc::NmpcReply<Model> reply = solver_.solve(request);
    if (answered_++ > 0 || !reply.solved) return reply;
    for (std::size_t i = 1; i < reply.solution.states.size(); ++i) {
      State& s = reply.solution.states[i];
      const Eigen::Vector3d surface = map_->nearest({s(Plant::kY), s(Plant::kZ), 0.0}).obstacle_point;
      s(Plant::kY) = surface.x();
      s(Plant::kZ) = surface.y();
    }
    reply.solution.inputs.front()(Plant::kThrust) = full_thrust_;
    first_input = reply.solution.inputs.front();
    return reply;
  }
  Input first_input = Input::Zero();

 private:
  nmpc::InProcessNmpcClient<Model> solver_;
  const geometry::ObstacleMap* map_;
  double full_thrust_;
  int answered_ = 0;
};

class FgNmpcRestart : public ::testing::Test, protected Fig3World {
 protected:
  // Line 23 as the record shows it: the POSS candidate was evaluated and its DSM is >= 0.
  static void expect_line_23_held(const StepRecord& record, int k) {
    EXPECT_TRUE(record.candidate_evaluated) << "step " << k;
    EXPECT_GE(record.dsm_candidate.value, 0.0) << "step " << k;
  }
};

TEST_F(FgNmpcRestart, AFirstSolutionThatFailsLine23IsNotApplied) {
  FirstAnswerIntoAnObstacle nmpc(ocp_, sqp_, map_);
  FgNmpc<Model> fg(law_, map_, scenario_.governor, nmpc, 5);
  fg.reset(scenario_.initial_state);
  StepRecord record;
  const Input u = fg.step(0, scenario_.initial_state, target(0), record);
  EXPECT_EQ(record.decision, Decision::kInit);
  EXPECT_EQ(record.source, CommandSource::kFallback);
  EXPECT_NE(record.reason.find("initial candidate fails line 23"), std::string::npos) << record.reason;
  EXPECT_NE(u, nmpc.first_input);
  // At rest the PSC rollout is the proven-safe backup (the paper's start).
  EXPECT_GE(record.dsm.value, 0.0);
  EXPECT_EQ(record.reason.find("not proven safe"), std::string::npos) << record.reason;
}

TEST_F(FgNmpcRestart, AGovernorRestartedInFlightChecksEveryCommandFromItsFirst) {
  nmpc::InProcessNmpcClient<Model> nmpc(ocp_, sqp_, map_);
  FgNmpc<Model> first(law_, map_, scenario_.governor, nmpc, 5);
  State x = scenario_.initial_state;
  first.reset(x);
  constexpr int kRestartAt = 90, kSteps = 300;
  for (int k = 0; k < kRestartAt; ++k) {
    StepRecord record;
    x = model_.step(x, first.step(k, x, target(k), record));
  }
  ASSERT_GT(x.segment<2>(Plant::kYDot).norm(), 0.3) << "the restart is meant to happen in flight";

  FgNmpc<Model> restarted(law_, map_, scenario_.governor, nmpc, 5);
  restarted.reset(x);
  int from_nmpc = 0;
  for (int k = kRestartAt; k < kSteps; ++k) {
    StepRecord record;
    const Input u = restarted.step(k, x, target(k), record);
    if (k == kRestartAt) {
      EXPECT_EQ(record.decision, Decision::kInit);
    }
    if (record.source == CommandSource::kNmpc) {
      ++from_nmpc;
      expect_line_23_held(record, k);
    }
    x = model_.step(x, u);
    ASSERT_GE(map_.min_distance(plant_.position(x)), 0.0) << "step " << k;
  }
  EXPECT_GT(from_nmpc, (kSteps - kRestartAt) / 2);
}

TEST_F(FgNmpcRestart, AStartThatNoCheckProvesSafeSaysSo) {
  // Toward obstacle o2 (centre [3, 0.1], radius 0.6) at 4 m/s, 0.5 m from its surface, and no answer
  // from the NMPC: the PSC backup cannot prove this x(0) safe, and the record says so.
  State x = State::Zero();
  x(Plant::kY) = 1.9;
  x(Plant::kZ) = 0.1;
  x(Plant::kYDot) = 4.0;
  struct Unanswered final : nmpc::NmpcClient<Model> {
    nmpc::NmpcReply<Model> solve(const nmpc::NmpcRequest<Model>&) override {
      nmpc::NmpcReply<Model> reply;
      reply.status = nmpc::SqpStatus::kDeadline;
      reply.reason = "no answer by the deadline";
      return reply;
    }
  } nmpc;
  FgNmpc<Model> fg(law_, map_, scenario_.governor, nmpc, 5);
  fg.reset(x);
  StepRecord record;
  fg.step(0, x, target(0), record);
  EXPECT_EQ(record.source, CommandSource::kFallback);
  EXPECT_LT(record.dsm.value, 0.0);
  EXPECT_NE(record.reason.find("initial NMPC solve failed: no answer by the deadline"), std::string::npos)
      << record.reason;
  EXPECT_NE(record.reason.find("x(0) not proven safe"), std::string::npos) << record.reason;
}

}  // namespace
}  // namespace fg::control
