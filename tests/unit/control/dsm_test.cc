#include "common/control/governor/dynamic_safety_margin.h"
#include "tests/unit/control/test_world.h"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <random>

namespace fg::control {
namespace {
using namespace testing;

struct Circle {
  Eigen::Vector2d c;
  double r;
};

class DsmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const auto& o : circles_) w_.map.add(geometry::ObstacleSpec::circle(o.c, o.r));
  }
  double clearance(const State& x) const {  // closed form, independent of FCL
    double d = 1e9;
    for (const auto& o : circles_) d = std::min(d, (x.head<2>() - o.c).norm() - o.r - w_.plant.collision_radius());
    return d;
  }
  TestWorld w_;
  std::vector<Circle> circles_{{{3.0, 0.0}, 0.6}, {{1.0, 2.5}, 0.5}, {{-2.0, -1.0}, 0.8}};
};

// The DSM is negative exactly when the PSC prediction it made violates a (margin-tightened) constraint,
// at a sample or between samples, or ends outside the terminal energy level set; checked against the
// prediction itself, each interval flown again by a fine RK4 (200 steps, the PSC input held).
TEST_F(DsmTest, NegativeExactlyWhenThePredictionViolates) {
  const DynamicSafetyMargin<Model> dsm(w_.law, w_.map, w_.tuning);
  const model::DiscreteModel<model::PlanarQuadrotor> fine(w_.plant, w_.model.sample_time() / 200, 1);
  const double ydot_max = w_.plant.parameters().lateral_speed_max - w_.tuning.state_bound_margin;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int negatives = 0, positives = 0;
  for (int trial = 0; trial < 300; ++trial) {
    State x = State::Zero();
    x.head<2>() = Eigen::Vector2d(1.0 + 2.5 * u(rng), 0.5 + 2.0 * u(rng));
    if (clearance(x) < 0.05) continue;
    x(3) = 3.0 * u(rng);
    x(4) = 3.0 * u(rng);
    x(2) = 0.3 * u(rng);
    const Reference v(x(0) + 2.0 * u(rng), x(1) + 2.0 * u(rng));
    std::vector<State> prediction;
    const DsmParts parts = dsm.evaluate(x, v, &prediction);
    ASSERT_EQ(static_cast<int>(prediction.size()), w_.tuning.prediction_steps);
    const State x_eq = w_.plant.equilibrium_state(v);
    const Input u_eq = w_.plant.equilibrium_input(v);
    bool violated = false, at_samples = false;
    for (std::size_t i = 0; i + 1 < prediction.size(); ++i) {  // y(i|k), i in [1, N_FG − 1]
      const State& xi = prediction[i];
      at_samples |= std::abs(xi(3)) > ydot_max || clearance(xi) < w_.tuning.obstacle_margin;
      const Input ui = w_.law.saturated(xi, x_eq, u_eq);
      State between = xi;
      for (int j = 0; j < 200 && !violated; ++j) {
        between = fine.step(between, ui);
        violated |= std::abs(between(3)) > ydot_max;
      }
    }
    violated |= at_samples;
    violated |= w_.law.energy(prediction.back(), x_eq) > dsm.energy_max(v);
    EXPECT_EQ(parts.value < 0.0, violated) << "trial " << trial << " dsm " << parts.value;
    EXPECT_DOUBLE_EQ(parts.value, std::min(parts.trajectory, parts.terminal_energy));
    (parts.value < 0.0 ? negatives : positives)++;
  }
  EXPECT_GT(negatives, 20);  // both outcomes were exercised
  EXPECT_GT(positives, 20);
}

// A fault trial's state (degraded mode, step 170 of fault_fig3 with seed 2131978304): every sample of
// the PSC prediction keeps |ẏ| <= ẏ_max − margin, but the plant between two samples does not (it
// reached |ẏ| = 3.0068). The DSM must see it.
TEST_F(DsmTest, SeesAPeakBetweenSamplesThatTheSamplesMiss) {
  const DynamicSafetyMargin<Model> dsm(w_.law, w_.map, w_.tuning);
  State x;
  x << 8.8778171948446811, 0.00030430061458797748, 0.88390068510769049, -1.3372324107715525, -0.21099204263428717,
      0.18376002535140323;
  const Reference v(7.4687877367322031, 0.22731538243491556);
  std::vector<State> prediction;
  const DsmParts parts = dsm.evaluate(x, v, &prediction);
  const double ydot_max = w_.plant.parameters().lateral_speed_max - w_.tuning.state_bound_margin;
  double at_samples = 0.0, between = 0.0;
  const model::DiscreteModel<model::PlanarQuadrotor> fine(w_.plant, w_.model.sample_time() / 200, 1);
  for (std::size_t i = 0; i + 1 < prediction.size(); ++i) {
    at_samples = std::max(at_samples, std::abs(prediction[i](3)));
    State xj = prediction[i];
    const Input u = w_.law.saturated(xj, w_.plant.equilibrium_state(v), w_.plant.equilibrium_input(v));
    for (int j = 0; j < 200; ++j) between = std::max(between, std::abs((xj = fine.step(xj, u))(3)));
  }
  ASSERT_LE(at_samples, ydot_max);  // the samples alone: safe
  ASSERT_GT(between, ydot_max);     // the path: not
  EXPECT_LT(parts.value, 0.0);
  EXPECT_LT(parts.states[0], 0.0);
}

TEST_F(DsmTest, RestingFarFromObstaclesIsSafeAndRushingIntoOneIsNot) {
  const DynamicSafetyMargin<Model> dsm(w_.law, w_.map, w_.tuning);
  const Reference v(0.0, -3.0);
  EXPECT_GT(dsm.evaluate(w_.plant.equilibrium_state(v), v).value, 0.0);
  State rushing = w_.plant.equilibrium_state(Reference(1.6, 0.0));
  rushing(3) = 2.9;  // towards the obstacle at [3, 0]
  EXPECT_LT(dsm.evaluate(rushing, Reference(1.6, 0.0)).value, 0.0);
}

// E_max(v) is the largest level set of E around x̄_v inside the linearised constraints: every state on
// it satisfies the input constraints of the PSC, the state bounds and (obstacles being convex) the
// true clearance; a slightly larger level set touches a constraint.
TEST_F(DsmTest, EnergyLevelSetLiesInsideTheConstraints) {
  const DynamicSafetyMargin<Model> dsm(w_.law, w_.map, w_.tuning);
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(w_.law.cost());
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const auto lo = w_.plant.input_lower(), hi = w_.plant.input_upper();
  const double vmax = w_.plant.parameters().lateral_speed_max - w_.tuning.state_bound_margin;
  for (const Reference& v : {Reference(1.5, 0.0), Reference(0.0, 2.5), Reference(-4.0, 3.0)}) {
    const double e_max = dsm.energy_max(v);
    ASSERT_GT(e_max, 0.0);
    const State x_eq = w_.plant.equilibrium_state(v);
    const Input u_eq = w_.plant.equilibrium_input(v);
    // Directions of energy 1: random ones, and for each linearised constraint cᵀx the one that meets it
    // first, P⁻¹c / sqrt(cᵀP⁻¹c).
    std::vector<State> directions;
    auto toward = [&](const State& c) {
      const State d = w_.law.cost_inverse() * c;
      directions.push_back(d / std::sqrt(c.dot(d)));
    };
    for (int j = 0; j < 2; ++j) {
      toward(w_.law.gain().row(j).transpose());
      toward(-w_.law.gain().row(j).transpose());
    }
    toward(State::Unit(3));
    toward(-State::Unit(3));
    for (const auto& o : circles_) {
      State c = State::Zero();
      c.head<2>() = (o.c - v).normalized();
      toward(c);
    }
    for (int s = 0; s < 4000; ++s) {
      Eigen::Matrix<double, 6, 1> dir;
      for (int i = 0; i < 6; ++i) dir(i) = n(rng);
      directions.push_back(llt.matrixU().solve(dir.normalized()));  // dxᵀ P dx = 1
    }
    double worst = 1e9;  // smallest slack seen on the level set scaled by 1.02
    for (const State& dx : directions) {
      const State x = x_eq + std::sqrt(e_max) * dx;
      EXPECT_NEAR(w_.law.energy(x, x_eq), e_max, 1e-6 * e_max);
      const Input u = w_.law.unsaturated(x, x_eq, u_eq);
      EXPECT_GE(u(0), lo(0) - 1e-9);
      EXPECT_LE(u(0), hi(0) + 1e-9);
      EXPECT_GE(u(1), lo(1) - 1e-9);
      EXPECT_LE(u(1), hi(1) + 1e-9);
      EXPECT_LE(std::abs(x(3)), vmax + 1e-9);
      EXPECT_GE(clearance(x), w_.tuning.obstacle_margin - 1e-9);
      const State bigger = x_eq + 1.02 * std::sqrt(e_max) * dx;
      const Input ub = w_.law.unsaturated(bigger, x_eq, u_eq);
      worst = std::min({worst, ub(0) - lo(0), hi(0) - ub(0), ub(1) - lo(1), hi(1) - ub(1), vmax - std::abs(bigger(3)),
                        clearance(bigger) - w_.tuning.obstacle_margin});
    }
    EXPECT_LT(worst, 0.0) << "E_max is not the largest level set for v = " << v.transpose();
  }
}

}  // namespace
}  // namespace fg::control

namespace fg::control {
namespace {
using namespace testing;

// The known region (beyond the paper): a prediction that leaves the ball the map was sensed in is
// unsafe, whatever the map holds; E_max shrinks for a v near the ball's boundary; without a region
// the DSM is the paper's.
TEST(DsmKnownRegion, APredictionLeavingTheSensedBallIsNegative) {
  TestWorld w;
  DynamicSafetyMargin<Model> dsm(w.law, w.map, w.tuning);  // no obstacles at all
  State at_rest = State::Zero();
  const Reference near(1.0, 0.0), far(4.0, 0.0);
  const double free_near = dsm.evaluate(at_rest, near).value;
  ASSERT_GT(free_near, 0.0);
  dsm.set_known_region(Eigen::Vector3d::Zero(), 2.5);
  ASSERT_TRUE(dsm.has_known_region());
  std::vector<State> prediction;
  const DsmParts inside = dsm.evaluate(at_rest, near, &prediction);
  double farthest = 0.0;
  for (const auto& x : prediction) farthest = std::max(farthest, x.head<2>().norm());
  EXPECT_LT(farthest, 2.5 - w.tuning.obstacle_margin);
  EXPECT_GT(inside.value, 0.0);
  EXPECT_GT(inside.known_region, 0.0);
  const DsmParts outside = dsm.evaluate(at_rest, far);  // v itself beyond the ball
  EXPECT_LT(outside.value, 0.0);
  EXPECT_LT(outside.known_region, 0.0);
  EXPECT_LT(outside.energy_max, 0.0);
  EXPECT_LT(dsm.energy_max(Reference(2.2, 0.0)), dsm.energy_max(Reference(1.0, 0.0)));
  dsm.set_known_region(Eigen::Vector3d::Zero(), 0.0);
  EXPECT_FALSE(dsm.has_known_region());
  EXPECT_EQ(dsm.evaluate(at_rest, near).value, free_near);
}

}  // namespace
}  // namespace fg::control
