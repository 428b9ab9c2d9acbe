#pragma once
// The planar quadrotor with the paper's tuning, shared by the control unit tests.
#include "common/control/terminal_law.h"
#include "common/control/tuning.h"
#include "common/geometry/obstacle_map.h"
#include "common/model/planar_quadrotor.h"

namespace fg::control::testing {

using Model = model::DiscreteModel<model::PlanarQuadrotor>;
using State = Model::State;
using Input = Model::Input;
using Reference = Model::Reference;

struct TestWorld {
  model::PlanarQuadrotor plant;
  Model model{plant, 0.05, 1};
  CostTuning cost;
  GovernorTuning tuning;
  TerminalLaw<Model> law{model, cost, Reference::Zero()};
  geometry::ObstacleMap map{plant.collision_radius()};
};

}  // namespace fg::control::testing
