#include "common/control/lqr.h"
#include "tests/unit/control/test_world.h"

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

namespace fg::control {
namespace {
using namespace testing;

TEST(Dare, ResidualBelowTolerance) {
  TestWorld w;
  EXPECT_LE(w.law.lqr().relative_residual, 1e-9);
  // The closed loop A − BK of the linearisation (30) is Schur stable and P is positive definite.
  Model::StateMatrix a;
  Model::InputMatrix b;
  w.model.jacobians(w.plant.equilibrium_state(Reference::Zero()), w.plant.equilibrium_input(Reference::Zero()), &a, &b);
  const Eigen::Matrix<double, 6, 6> closed = a - b * w.law.gain();
  EXPECT_LT(closed.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  using Symmetric = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>;
  EXPECT_GT(Symmetric(w.law.cost()).eigenvalues().minCoeff(), 0.0);
}

TEST(Dare, RandomSystemsSatisfyTheEquation) {
  std::srand(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix<double, 4, 4> a = Eigen::Matrix<double, 4, 4>::Random() * 1.2;
    const Eigen::Matrix<double, 4, 2> b = Eigen::Matrix<double, 4, 2>::Random();
    const Eigen::Matrix<double, 4, 4> m = Eigen::Matrix<double, 4, 4>::Random();
    const Eigen::Matrix<double, 4, 4> q = m * m.transpose() + 0.1 * Eigen::Matrix<double, 4, 4>::Identity();
    const Eigen::Matrix<double, 2, 2> r = Eigen::Matrix<double, 2, 2>::Identity();
    const auto s = solve_dare<4, 2>(a, b, q, r);
    EXPECT_LE(s.relative_residual, 1e-9) << "trial " << trial;
    EXPECT_LT((a - b * s.K).eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  }
}

TEST(Psc, SaturatesAndVanishesAtEquilibrium) {
  TestWorld w;
  const Reference v(2.0, 3.0);
  const State x_eq = w.plant.equilibrium_state(v);
  EXPECT_LT((w.law(x_eq, v) - w.plant.equilibrium_input(v)).norm(), 1e-12);  // (29) at x̄_v: ū_v
  State far = x_eq;
  far(1) -= 50.0;  // far below: the unsaturated thrust exceeds T_max
  EXPECT_GT(w.law.unsaturated(far, x_eq, w.plant.equilibrium_input(v))(0), 40.0);
  EXPECT_DOUBLE_EQ(w.law(far, v)(0), 40.0);
  far(1) += 100.0;  // far above: thrust would be negative
  EXPECT_DOUBLE_EQ(w.law(far, v)(0), 0.0);
}

TEST(Poss, ShiftsAndPadsWithThePsc) {
  TestWorld w;
  const Reference v(1.0, 0.5);
  Trajectory<Model> t;
  t.states.push_back(State::Zero());
  for (int i = 0; i < 5; ++i) {
    t.inputs.push_back(w.law(t.states.back(), v));
    t.states.push_back(w.model.step(t.states.back(), t.inputs.back()));
  }
  const auto s = poss(t, w.law, v);
  ASSERT_EQ(s.horizon(), 5);
  ASSERT_EQ(s.states.size(), 6u);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(s.states[static_cast<std::size_t>(i)], t.states[static_cast<std::size_t>(i) + 1]);  // (16)
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(s.inputs[static_cast<std::size_t>(i)], t.inputs[static_cast<std::size_t>(i) + 1]);  // (17)
  EXPECT_EQ(s.inputs.back(), w.law(t.states.back(), v));
  EXPECT_EQ(s.states.back(), w.model.step(t.states.back(), s.inputs.back()));
  // The shifted trajectory is dynamically consistent.
  for (int i = 0; i < 5; ++i)
    EXPECT_LT((w.model.step(s.states[static_cast<std::size_t>(i)], s.inputs[static_cast<std::size_t>(i)]) -
               s.states[static_cast<std::size_t>(i) + 1])
                  .norm(),
              1e-12);
  Trajectory<Model> bad;
  EXPECT_THROW(poss(bad, w.law, v), std::invalid_argument);
}

}  // namespace
}  // namespace fg::control
