#include "common/control/nmpc/sqp.h"
#include "common/config/scenario.h"
#include "common/control/erg_psc.h"
#include "common/control/fg_nmpc.h"
#include "common/control/simulation.h"
#include "tests/unit/control/test_world.h"

#include <gtest/gtest.h>

#include <random>

namespace fg::control {
namespace {
using namespace testing;

// OCP instances taken from the Fig. 3 scenario: the states and auxiliary references of an
// ERG+PSC flight, each solved by the SQP from the PSC rollout (the warm start of line 4).
class SqpOnFig3 : public ::testing::Test {
 protected:
  config::LoadedScenario scenario_ = config::load_scenario_file(FG_SOURCE_DIR "/deploy/scenarios/paper_fig3.textproto");
  model::PlanarQuadrotor plant_{scenario_.vehicle};
  Model model_{plant_, scenario_.governor.sample_time, 1};
  geometry::ObstacleMap map_ = scenario_.make_map();
  TerminalLaw<Model> law_{model_, scenario_.cost, Reference::Zero()};

  struct Instance {
    State x;
    Reference v;
  };
  std::vector<Instance> instances(int count) {
    ErgPsc<Model> erg(law_, map_, scenario_.governor);
    std::vector<TimedTarget> targets;
    for (const auto& t : scenario_.targets) targets.push_back({t.time, plant_.reference_position(t.r)});
    SimulationOptions options;
    options.duration = scenario_.duration;
    const auto run = simulate<Model>(plant_, erg, map_, scenario_.initial_state, targets, options);
    std::vector<Instance> out;
    const std::size_t stride = run.steps.size() / static_cast<std::size_t>(count);
    for (std::size_t k = stride; k < run.steps.size(); k += stride) {
      // A reference ahead of the flown one, so that the OCP has work to do.
      const Eigen::Vector3d v =
          run.steps[k].record.v + 0.3 * (run.steps[k].record.r - run.steps[k].record.v).normalized();
      out.push_back(
          {run.steps[k].x, plant_.reference_from_position(
                               run.steps[k].record.v.isApprox(run.steps[k].record.r) ? run.steps[k].record.v : v)});
    }
    return out;
  }
};

TEST_F(SqpOnFig3, ConvergedPointsAreFirstOrderOptimalAndLocallyMinimal) {
  for (int horizon : {5, 15}) {
    nmpc::OcpSettings settings;
    settings.horizon = horizon;
    const nmpc::Ocp<Model> ocp(law_, scenario_.cost, settings);
    nmpc::SqpSettings sqp_settings;
    sqp_settings.max_iterations = 50;
    nmpc::SqpSolver<Model> sqp(ocp, sqp_settings);
    std::mt19937 rng(horizon);
    std::normal_distribution<double> noise(0.0, 1.0);
    int converged = 0;
    for (const auto& instance : instances(20)) {
      const auto warm = psc_rollout(law_, instance.x, instance.v, horizon);
      const auto r = sqp.solve(instance.x, instance.v, warm, map_);
      if (r.status != nmpc::SqpStatus::kConverged) continue;
      ++converged;
      EXPECT_LE(r.kkt_residual, 1e-5) << "N " << horizon;
      EXPECT_LE(r.dynamics_violation, 1e-8);
      // No feasible neighbour (inputs perturbed within their bounds, states re-simulated) is cheaper.
      for (int trial = 0; trial < 20; ++trial) {
        Trajectory<Model> t;
        t.states.push_back(instance.x);
        for (int i = 0; i < horizon; ++i) {
          Input du(noise(rng), noise(rng));
          const Input u = (r.trajectory.inputs[static_cast<std::size_t>(i)] + 1e-3 * du)
                              .cwiseMax(plant_.input_lower())
                              .cwiseMin(plant_.input_upper());
          t.inputs.push_back(u);
          t.states.push_back(model_.step(t.states.back(), u));
        }
        EXPECT_GE(ocp.objective(t, instance.v, map_), r.objective - 1e-7 * std::abs(r.objective));
      }
    }
    EXPECT_GE(converged, 15) << "N " << horizon;  // most instances converge within 50 iterations
  }
}

TEST_F(SqpOnFig3, ReportsNonFiniteInput) {
  nmpc::OcpSettings settings;
  const nmpc::Ocp<Model> ocp(law_, scenario_.cost, settings);
  nmpc::SqpSolver<Model> sqp(ocp, nmpc::SqpSettings{});
  const Reference v(1.0, 0.0);
  auto warm = psc_rollout(law_, State::Zero(), v, settings.horizon);
  State x = State::Zero();
  x(2) = std::nan("");
  EXPECT_EQ(sqp.solve(x, v, warm, map_).status, nmpc::SqpStatus::kNonFiniteInput);
  warm.inputs[2](0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sqp.solve(State::Zero(), v, warm, map_).status, nmpc::SqpStatus::kNonFiniteInput);
  const auto short_warm = psc_rollout(law_, State::Zero(), v, settings.horizon - 1);
  EXPECT_EQ(sqp.solve(State::Zero(), v, short_warm, map_).status, nmpc::SqpStatus::kNonFiniteInput);
  const auto ok = sqp.solve(State::Zero(), v, psc_rollout(law_, State::Zero(), v, settings.horizon), map_,
                            std::chrono::steady_clock::now() - std::chrono::seconds(1));
  EXPECT_EQ(ok.status, nmpc::SqpStatus::kDeadline);
}

}  // namespace
}  // namespace fg::control
