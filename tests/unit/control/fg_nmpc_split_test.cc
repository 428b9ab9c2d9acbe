// Algorithm 1 in two halves (Controller::begin/finish, as fg_governor runs it across DDS) against
// the blocking step (as `fgctl sim` runs it): the same commands and decisions, step for step.
#include "common/config/scenario.h"
#include "common/control/erg_psc.h"
#include "common/control/fg_nmpc.h"
#include "tests/unit/control/fig3_world.h"

#include <gtest/gtest.h>

#include <set>

namespace fg::control {
namespace {
using namespace testing;

// The in-process NMPC, except that it does not solve for the steps in [first, last].
class UnsolvedWindow final : public nmpc::NmpcClient<Model> {
 public:
  UnsolvedWindow(const nmpc::Ocp<Model>& ocp, const nmpc::SqpSettings& settings, const geometry::ObstacleMap& map,
                 int first, int last)
      : solver_(ocp, settings, map), first_(first), last_(last) {}
  nmpc::NmpcReply<Model> solve(const nmpc::NmpcRequest<Model>& request) override {
    if (request.seq < first_ || request.seq > last_) return solver_.solve(request);
    nmpc::NmpcReply<Model> reply;
    reply.status = nmpc::SqpStatus::kDeadline;
    reply.reason = "no answer by the deadline";
    return reply;
  }

 private:
  nmpc::InProcessNmpcClient<Model> solver_;
  int first_, last_;
};

class FgNmpcSplit : public ::testing::Test, protected Fig3World {};

TEST_F(FgNmpcSplit, HalvesAnsweredByTheCallerGiveTheBlockingStepsCommands) {
  constexpr int kSteps = 200, kFirstUnsolved = 40, kLastUnsolved = 52;
  UnsolvedWindow blocking_nmpc(ocp_, sqp_, map_, kFirstUnsolved, kLastUnsolved);
  UnsolvedWindow caller_nmpc(ocp_, sqp_, map_, kFirstUnsolved, kLastUnsolved);
  FgNmpc<Model> blocking(law_, map_, scenario_.governor, blocking_nmpc, 5);
  FgNmpc<Model> split(law_, map_, scenario_.governor, caller_nmpc, 5);
  blocking.enable_degraded_mode(2);
  split.enable_degraded_mode(2);
  State x_blocking = scenario_.initial_state, x_split = scenario_.initial_state;
  blocking.reset(x_blocking);
  split.reset(x_split);
  std::set<Decision> decisions;
  std::set<CommandSource> sources;
  int requests = 0;
  for (int k = 0; k < kSteps; ++k) {
    StepRecord blocking_record, split_record;
    const Input u_blocking = blocking.step(k, x_blocking, target(k), blocking_record);
    StepStart<Model> start = split.begin(k, x_split, target(k), split_record);
    Input u_split = start.input;
    if (start.request) {
      ++requests;
      u_split = split.finish(caller_nmpc.solve(*start.request), split_record);
    }
    ASSERT_EQ(u_split, u_blocking) << "step " << k;
    ASSERT_EQ(split_record.decision, blocking_record.decision) << "step " << k;
    ASSERT_EQ(split_record.source, blocking_record.source) << "step " << k;
    ASSERT_EQ(split_record.v, blocking_record.v) << "step " << k;
    ASSERT_EQ(split_record.kappa, blocking_record.kappa) << "step " << k;
    EXPECT_GE(split_record.governor_seconds, 0.0);
    EXPECT_GE(split_record.controller_seconds, 0.0);
    decisions.insert(split_record.decision);
    sources.insert(split_record.source);
    x_blocking = model_.step(x_blocking, u_blocking);
    x_split = model_.step(x_split, u_split);
  }
  // The run went through the branches that carry state from begin() to finish().
  EXPECT_TRUE(decisions.count(Decision::kInit));
  EXPECT_TRUE(decisions.count(Decision::kApplied));
  EXPECT_TRUE(decisions.count(Decision::kSolverFailed));
  EXPECT_TRUE(sources.count(CommandSource::kFallback));
  EXPECT_TRUE(sources.count(CommandSource::kPsc));  // the degraded mode
  EXPECT_GT(requests, kSteps / 2);
}

TEST_F(FgNmpcSplit, HalvesOutOfOrderAreALogicError) {
  nmpc::InProcessNmpcClient<Model> nmpc(ocp_, sqp_, map_);
  FgNmpc<Model> fg(law_, map_, scenario_.governor, nmpc, 5);
  fg.reset(scenario_.initial_state);
  StepRecord record;
  EXPECT_THROW(fg.finish(nmpc::NmpcReply<Model>{}, record), std::logic_error);
  const StepStart<Model> start = fg.begin(0, scenario_.initial_state, target(0), record);
  ASSERT_TRUE(start.request.has_value());  // k = 0 asks line 4's NMPC
  EXPECT_THROW(fg.begin(1, scenario_.initial_state, target(1), record), std::logic_error);
  EXPECT_NO_THROW(fg.finish(nmpc.solve(*start.request), record));
  fg.reset(scenario_.initial_state);  // a reset drops a begun step too
  fg.begin(0, scenario_.initial_state, target(0), record);
  fg.reset(scenario_.initial_state);
  EXPECT_THROW(fg.finish(nmpc::NmpcReply<Model>{}, record), std::logic_error);
}

TEST_F(FgNmpcSplit, AControllerWithoutNmpcEndsTheStepInItsFirstHalf) {
  ErgPsc<Model> erg(law_, map_, scenario_.governor);
  ErgPsc<Model> reference(law_, map_, scenario_.governor);
  erg.reset(scenario_.initial_state);
  reference.reset(scenario_.initial_state);
  StepRecord record, reference_record;
  const StepStart<Model> start = erg.begin(0, scenario_.initial_state, target(0), record);
  EXPECT_FALSE(start.request.has_value());
  EXPECT_EQ(start.input, reference.step(0, scenario_.initial_state, target(0), reference_record));
  EXPECT_THROW(erg.finish(nmpc::NmpcReply<Model>{}, record), std::logic_error);
}

}  // namespace
}  // namespace fg::control
