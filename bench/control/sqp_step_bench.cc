// The NMPC's SQP (Appendix A) on the Fig. 3 world for each horizon N of Table I: one Gauss-Newton
// iteration (linearise the OCP (28), solve the QP (32), line search on the ℓ1 merit), and a whole
// solve from the PSC rollout warm start (Algorithm 1, line 4) with the paper's limits (15 SQP, 25 QP
// iterations). Together with the SQP iterations per step of `fgctl bench table1` they bound the
// controller's time per step.
#include "common/config/scenario.h"
#include "common/control/fg_nmpc.h"
#include "common/control/nmpc/ocp.h"
#include "common/control/nmpc/sqp.h"
#include "common/control/terminal_law.h"
#include "common/model/planar_quadrotor.h"

#include <benchmark/benchmark.h>

#include <string>

namespace {

using Model = fg::model::DiscreteModel<fg::model::PlanarQuadrotor>;
namespace nmpc = fg::control::nmpc;

struct Fig3Ocp {
  fg::config::LoadedScenario scenario =
      fg::config::load_scenario_file(FG_SOURCE_DIR "/deploy/scenarios/paper_fig3.textproto");
  fg::model::PlanarQuadrotor plant{scenario.vehicle};
  Model model{plant, scenario.governor.sample_time, scenario.model_substeps};
  fg::control::TerminalLaw<Model> law{model, scenario.cost, Model::Reference::Zero()};
  fg::geometry::ObstacleMap map = scenario.make_map();
  nmpc::Ocp<Model> ocp;

  explicit Fig3Ocp(int horizon) : ocp(law, scenario.cost, settings(scenario, horizon)) {}

  static nmpc::OcpSettings settings(const fg::config::LoadedScenario& s, int horizon) {
    nmpc::OcpSettings o;
    o.horizon = horizon;
    o.obstacle_margin = s.governor.obstacle_margin;
    o.state_bound_margin = s.governor.state_bound_margin;
    return o;
  }
  // One SQP iteration, or the scenario's limit (the paper's 15).
  nmpc::SqpSettings sqp(bool one_iteration) const {
    nmpc::SqpSettings s;
    s.max_iterations = one_iteration ? 1 : scenario.nmpc.sqp_max_iterations;
    s.max_qp_iterations = scenario.nmpc.qp_max_iterations;
    return s;
  }
};

// The start of Fig. 3: moving along y at 0.8 m/s, v = [1.5, −0.3] ahead, the obstacle at [3, 0.1] in
// reach of the longer horizons.
Model::State start_state() {
  Model::State x = Model::State::Zero();
  x(3) = 0.8;
  return x;
}
const Model::Reference kAhead(1.5, -0.3);

void run(benchmark::State& state, bool one_iteration) {
  const int horizon = static_cast<int>(state.range(0));
  const Fig3Ocp problem(horizon);
  nmpc::SqpSolver<Model> solver(problem.ocp, problem.sqp(one_iteration));
  const Model::State x = start_state();
  const auto warm = fg::control::psc_rollout(problem.law, x, kAhead, horizon);
  int iterations = 0, qp_iterations = 0;
  for (auto _ : state) {
    const auto result = solver.solve(x, kAhead, warm, problem.map);
    iterations = result.iterations;
    qp_iterations = result.qp_iterations;
    benchmark::DoNotOptimize(result.objective);
  }
  state.SetLabel("N = " + std::to_string(horizon) + ", " + std::to_string(iterations) + " SQP / " +
                 std::to_string(qp_iterations) + " QP iterations");
}

void BM_SqpStep(benchmark::State& state) { run(state, true); }
void BM_SqpSolve(benchmark::State& state) { run(state, false); }
BENCHMARK(BM_SqpStep)->Arg(5)->Arg(10)->Arg(15)->Arg(40)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SqpSolve)->Arg(5)->Arg(10)->Arg(15)->Arg(40)->Arg(60)->Unit(benchmark::kMicrosecond);

}  // namespace
