#pragma once
// Fig. 3's scenario (deploy/scenarios/paper_fig3.textproto) with its NMPC at N = 5 and the mission's
// target at each step: the world of the control tests that fly Algorithm 1 (fixtures derive from it).
// Needs FG_SOURCE_DIR.
#include "common/config/scenario.h"
#include "common/control/nmpc/nmpc_client.h"
#include "tests/unit/control/test_world.h"

namespace fg::control::testing {

class Fig3World {
 protected:
  config::LoadedScenario scenario_ = config::load_scenario_file(FG_SOURCE_DIR "/deploy/scenarios/paper_fig3.textproto");
  model::PlanarQuadrotor plant_{scenario_.vehicle};
  Model model_{plant_, scenario_.governor.sample_time, scenario_.model_substeps};
  geometry::ObstacleMap map_ = scenario_.make_map();
  TerminalLaw<Model> law_{model_, scenario_.cost, plant_.reference_of_state(scenario_.initial_state)};
  nmpc::Ocp<Model> ocp_{law_, scenario_.cost, settings()};
  nmpc::SqpSettings sqp_;

  static nmpc::OcpSettings settings() {
    nmpc::OcpSettings s;
    s.horizon = 5;
    return s;
  }
  // The mission's target r(k): the last one requested by t = k Ts.
  Eigen::Vector3d target(int k) const {
    const double t = k * scenario_.governor.sample_time;
    Eigen::Vector3d r = plant_.reference_position(scenario_.targets.front().r);
    for (const auto& target : scenario_.targets)
      if (target.time <= t + 1e-9) r = plant_.reference_position(target.r);
    return r;
  }
};

}  // namespace fg::control::testing
