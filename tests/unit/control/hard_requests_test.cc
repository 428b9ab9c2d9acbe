// NMPC requests of Fig. 3 that an SQP weaker than ours did not finish within its 15 iterations
// (tests/data/hard_requests*.txt): the SQP as built converges on each within its limit, to the
// optimum a long solve found.
#include "common/config/scenario.h"
#include "common/control/nmpc/recorded_request.h"
#include "services/common/control_stack.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <string>

namespace fg::control::nmpc {
namespace {

using Model = services::Model;

// Each file: the requests the SQP named by `baseline` did not finish, recorded by `fgctl bench
// convergence --record-hard FILE --record-against BASELINE`.
// The first input must match the optimum's to `input_tolerance`.
void expect_converged_where_the_baseline_did_not(const std::string& file, const std::string& baseline,
                                                 double input_tolerance) {
  const config::LoadedScenario scenario =
      config::load_scenario_file(FG_SOURCE_DIR "/deploy/scenarios/paper_fig3.textproto");
  const geometry::ObstacleMap map = scenario.make_map();
  std::ifstream in(std::string(FG_SOURCE_DIR "/tests/data/") + file);
  ASSERT_TRUE(in) << file;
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
    const std::string which = file + ": N = " + std::to_string(r.horizon) + ", request " + std::to_string(r.seq);
    ASSERT_EQ(result.status, SqpStatus::kConverged)
        << which << ": " << to_string(result.status) << " after " << result.iterations << " iterations";
    EXPECT_LE(std::abs(result.objective - r.objective), 1e-8 * std::abs(r.objective)) << which;
    EXPECT_LE((result.trajectory.inputs.front() - r.first_input).lpNorm<Eigen::Infinity>(), input_tolerance) << which;
    // The baseline on the same request still does not finish (the data's reason to be here), so
    // that this test keeps meaning what it says.
    SqpSettings settings = stack->sqp;
    settings.max_total_qp_iterations = std::numeric_limits<int>::max();  // the paper's limits only
    if (baseline == "gauss-newton") {
      settings.exact_hessian = false;
    } else {
      settings.second_order_correction = false;
      settings.damping = 0.0;
      settings.qp_cold_restart = false;
    }
    const SqpStatus before = SqpSolver<Model>(stack->ocp, settings).solve(r.x, r.v, r.warm_start, map).status;
    EXPECT_TRUE(before == SqpStatus::kIterationLimit || before == SqpStatus::kQpFailure)
        << which << ": " << to_string(before);
  }
  EXPECT_GE(count, 3);
}

// Appendix A's Gauss-Newton SQP ran out of iterations on these; the curvature of the dynamics in
// the QPs makes them finish.
TEST(HardRequests, TheGaussNewtonSqpsFailuresConvergeToTheStoredOptimum) {
  expect_converged_where_the_baseline_did_not("hard_requests.txt", "gauss-newton", 1e-6);
}

// The exact-Hessian SQP without its refinements ran out of iterations or QP iterations on these;
// the second-order correction, the damping and the QP's cold restart make them finish. They end
// with a KKT residual of 1e-6 to 1e-8 (their last steps are fast but not quadratic), within the
// 1e-5 tolerance; at that residual the first input is within 1e-4 of the optimum (measured: 6e-5
// at most), not 1e-6.
TEST(HardRequests, TheUnrefinedExactSqpsFailuresConvergeToTheStoredOptimum) {
  expect_converged_where_the_baseline_did_not("hard_requests_exact.txt", "exact-unrefined", 1e-4);
}

}  // namespace
}  // namespace fg::control::nmpc
