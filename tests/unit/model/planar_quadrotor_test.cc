#include "common/model/planar_quadrotor.h"

#include <gtest/gtest.h>

#include <random>

namespace fg::model {
namespace {

using Model = DiscreteModel<PlanarQuadrotor>;

TEST(PlanarQuadrotor, JacobiansMatchCentralFiniteDifferences) {
  const Model model(PlanarQuadrotor{}, 0.05, 2);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Model::State x;
    for (int i = 0; i < 6; ++i) x(i) = 2.0 * unit(rng);
    const Model::Input u(20.0 + 15.0 * unit(rng), 4.0 * unit(rng));
    Model::StateMatrix a;
    Model::InputMatrix b;
    Model::State fx;
    model.jacobians(x, u, &a, &b, &fx);
    EXPECT_LT((fx - model.step(x, u)).norm(), 1e-12);
    const double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      Model::State e = Model::State::Zero();
      e(i) = h;
      const Model::State column = (model.step(x + e, u) - model.step(x - e, u)) / (2 * h);
      EXPECT_LT((column - a.col(i)).norm(), 1e-7) << "column " << i << " of A, trial " << trial;
    }
    for (int j = 0; j < 2; ++j) {
      Model::Input e = Model::Input::Zero();
      e(j) = h;
      const Model::State column = (model.step(x, u + e) - model.step(x, u - e)) / (2 * h);
      EXPECT_LT((column - b.col(j)).norm(), 1e-7) << "column " << j << " of B, trial " << trial;
    }
  }
}

TEST(PlanarQuadrotor, EquilibriaAreFixedPointsAndInvertible) {
  const PlanarQuadrotor plant;
  const Model model(plant, 0.05, 1);
  for (const auto& v :
       {PlanarQuadrotor::Reference(0, 0), PlanarQuadrotor::Reference(9, -3.5), PlanarQuadrotor::Reference(-1, 7)}) {
    const auto x = plant.equilibrium_state(v);
    const auto u = plant.equilibrium_input(v);
    EXPECT_LT(plant.derivative<double>(x, u).norm(), 1e-12);  // (3): f(x̄_v, ū_v) = x̄_v
    EXPECT_LT((model.step(x, u) - x).norm(), 1e-12);
    EXPECT_EQ(plant.reference_of_state(x), v);  // m_x⁻¹(m_x(v)) = v
    EXPECT_EQ(plant.equilibrium_output(v), v);  // m_z(v) = position
    EXPECT_DOUBLE_EQ(u(0), 2.0 * 9.81);
    EXPECT_DOUBLE_EQ(u(1), 0.0);
  }
}

TEST(PlanarQuadrotor, Rk4ConvergesWithSubsteps) {
  const PlanarQuadrotor plant;
  const Model::State x = (Model::State() << 0, 0, 0.4, 1.0, -0.5, 2.0).finished();
  const Model::Input u(25.0, -1.5);
  const Model::State fine = Model(plant, 0.05, 256).step(x, u);
  const double e1 = (Model(plant, 0.05, 1).step(x, u) - fine).norm();
  const double e2 = (Model(plant, 0.05, 2).step(x, u) - fine).norm();
  EXPECT_GT(e1, 0.0);
  EXPECT_GT(e1 / e2, 10.0);  // fourth order: about 16
}

TEST(PlanarQuadrotor, RejectsBadParameters) {
  PlanarQuadrotorParameters p;
  p.mass = -1.0;
  EXPECT_THROW(PlanarQuadrotor{p}, std::invalid_argument);
  p = {};
  p.thrust_max = 10.0;  // below the hover thrust m g
  EXPECT_THROW(PlanarQuadrotor{p}, std::invalid_argument);
  p = {};
  p.collision_radius = std::nan("");
  EXPECT_THROW(PlanarQuadrotor{p}, std::invalid_argument);
  EXPECT_THROW(Model(PlanarQuadrotor{}, 0.0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace fg::model
