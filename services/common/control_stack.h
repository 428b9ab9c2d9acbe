#pragma once
// The control pieces of one scenario, built the same way by `fgctl sim`, the governor service and the
// NMPC service, so that a lockstep run over DDS computes exactly what the in-process run computes.
#include "common/config/scenario.h"
#include "common/control/nmpc/ocp.h"
#include "common/control/nmpc/sqp.h"
#include "common/control/terminal_law.h"
#include "common/model/planar_quadrotor.h"
#include "common/model/vehicle_model.h"

#include <algorithm>

namespace fg::services {

using Model = model::DiscreteModel<model::PlanarQuadrotor>;

// Holds references between its members: built in place, never copied or moved.
struct ControlStack {
  ControlStack(const config::LoadedScenario& scenario, int nmpc_horizon)
      : plant(scenario.vehicle),
        model(plant, scenario.governor.sample_time, scenario.model_substeps),
        law(model, scenario.cost, plant.reference_of_state(scenario.initial_state)),
        ocp(law, scenario.cost, ocp_settings(scenario, nmpc_horizon)),
        sqp(sqp_settings(scenario)),
        horizon(nmpc_horizon) {}
  ControlStack(const ControlStack&) = delete;
  ControlStack& operator=(const ControlStack&) = delete;

  static control::nmpc::OcpSettings ocp_settings(const config::LoadedScenario& scenario, int horizon) {
    control::nmpc::OcpSettings s;
    s.horizon = std::max(horizon, 1);
    s.obstacle_margin = scenario.governor.obstacle_margin;
    s.state_bound_margin = scenario.governor.state_bound_margin;
    return s;
  }
  static control::nmpc::SqpSettings sqp_settings(const config::LoadedScenario& scenario) {
    control::nmpc::SqpSettings s;
    s.max_iterations = scenario.nmpc.sqp_max_iterations;
    s.max_qp_iterations = scenario.nmpc.qp_max_iterations;
    s.exact_hessian = scenario.nmpc.exact_hessian;
    return s;
  }

  const model::PlanarQuadrotor plant;
  const Model model;
  const control::TerminalLaw<Model> law;
  const control::nmpc::Ocp<Model> ocp;
  const control::nmpc::SqpSettings sqp;
  const int horizon;
};

}  // namespace fg::services
