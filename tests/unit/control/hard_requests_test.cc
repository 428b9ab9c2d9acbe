// The NMPC requests of Fig. 3 that the paper's Gauss-Newton SQP did not finish within its 15
// iterations, recorded by `fgctl bench convergence --record-hard` (tests/data/hard_requests.txt):
// the SQP as built now converges on each within its limit, to the optimum a long solve found.
#include "common/config/scenario.h"
#include "common/control/nmpc/recorded_request.h"
#include "services/common/control_stack.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <memory>

namespace fg::control::nmpc {
namespace {

using Model = services::Model;

TEST(HardRequests, ConvergeWithinTheLimitToTheStoredOptimum) {
  const config::LoadedScenario scenario = config::load_scenario_file(FG_SOURCE_DIR "/deploy/scenarios/paper_fig3.textproto");
  const geometry::ObstacleMap map = scenario.make_map();
  std::ifstream in(FG_SOURCE_DIR "/tests/data/hard_requests.txt");
  ASSERT_TRUE(in) << "tests/data/hard_requests.txt";
  std::map<int, std::unique_ptr<services::ControlStack>> stacks;  // per horizon
  RecordedRequest<Model> r;
  int count = 0;
  while (read_recorded_request(in, &r)) {
    ++count;
    auto& stack = stacks[r.horizon];
    if (!stack) stack = std::make_unique<services::ControlStack>(scenario, r.horizon);
    ASSERT_EQ(stack->sqp.max_iterations, 15);
    SqpSolver<Model> solver(stack->ocp, stack->sqp);
    const SqpResult<Model> result = solver.solve(r.x, r.v, r.warm_start, map);
    const std::string which = "N = " + std::to_string(r.horizon) + ", request " + std::to_string(r.seq);
    ASSERT_EQ(result.status, SqpStatus::kConverged) << which << ": " << to_string(result.status) << " after "
                                                    << result.iterations << " iterations";
    EXPECT_LE(std::abs(result.objective - r.objective), 1e-8 * std::abs(r.objective)) << which;
    EXPECT_LE((result.trajectory.inputs.front() - r.first_input).lpNorm<Eigen::Infinity>(), 1e-6) << which;
    // The Gauss-Newton SQP of Appendix A on the same request: still out of iterations (the data's
    // reason to be here), so that this test keeps meaning what it says.
    SqpSettings gauss_newton = stack->sqp;
    gauss_newton.exact_hessian = false;
    EXPECT_EQ(SqpSolver<Model>(stack->ocp, gauss_newton).solve(r.x, r.v, r.warm_start, map).status, SqpStatus::kIterationLimit)
        << which;
  }
  EXPECT_GE(count, 3);
}

}  // namespace
}  // namespace fg::control::nmpc
