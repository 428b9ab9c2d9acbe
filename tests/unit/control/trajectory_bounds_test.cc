#include "common/control/governor/trajectory_bounds.h"

#include "tests/unit/control/test_world.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

namespace fg::control {
namespace {

using testing::Input;
using testing::State;
using testing::TestWorld;
using Quad = model::PlanarQuadrotor;

// The true path over one interval with u held: RK4 in 2,000 substeps, ẏ's extremes along the way.
struct DensePath {
  State end;
  double ydot_min = 0.0, ydot_max = 0.0;
};

DensePath fly(const Quad& plant, State x, const Input& u, double h) {
  constexpr int kSubsteps = 2000;
  const double dt = h / kSubsteps;
  DensePath path{x, x(Quad::kYDot), x(Quad::kYDot)};
  for (int i = 0; i < kSubsteps; ++i) {
    const State k1 = plant.derivative(x, u), k2 = plant.derivative<double>(x + 0.5 * dt * k1, u);
    const State k3 = plant.derivative<double>(x + 0.5 * dt * k2, u), k4 = plant.derivative<double>(x + dt * k3, u);
    x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    path.ydot_min = std::min(path.ydot_min, x(Quad::kYDot));
    path.ydot_max = std::max(path.ydot_max, x(Quad::kYDot));
  }
  path.end = x;
  return path;
}

// Intervals near the |ẏ| <= 3 bound (27) with random tilt, rates and inputs within the flight
// envelope (the cubic's error: 2.9e-4 m/s at most here; ~1e-3 m/s at |φ̇| ~ 20 rad/s): the margin between the
// nodes matches the true path's, and every interval whose nodes are inside while its path leaves
// the bound in between is caught (negative), which a check at the nodes alone would pass.
TEST(TrajectoryBounds, MarginBetweenNodesMatchesTheTruePath) {
  const TestWorld w;
  const double h = w.model.sample_time();
  const double bound = w.plant.parameters().lateral_speed_max;
  std::mt19937 rng(11);
  // The flight envelope seen in the fault trials: |φ| <= 0.81, |φ̇| <= 4.5 rad/s.
  std::uniform_real_distribution<double> tilt(-0.8, 0.8), speed(2.9, 3.0), rate(-5.0, 5.0), thrust(0.0, 40.0),
      torque(-5.0, 5.0), climb(-1.0, 1.0), back_tilt(-0.15, -0.03), crossing(0.4, 0.7);
  int peaks_caught = 0;
  double worst_error = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    State x;
    x << 0.0, 0.0, tilt(rng), speed(rng), climb(rng), rate(rng);
    if (trial % 2 == 1) {  // tilted forward and rotating back through level mid-interval: ÿ changes sign
      x(Quad::kPhi) = back_tilt(rng);
      x(Quad::kPhiDot) = -x(Quad::kPhi) / (crossing(rng) * h);
    }
    const Input u(thrust(rng), torque(rng));
    const DensePath path = fly(w.plant, x, u, h);
    Trajectory<testing::Model> t;
    t.states = {x, path.end};
    t.inputs = {u};
    const double margin = inter_sample_state_margin(w.model, t);
    const double truth = std::min(path.ydot_min + bound, bound - path.ydot_max);
    EXPECT_NEAR(margin, truth, 5e-4) << "trial " << trial;  // seen: 2.9e-4 at most
    worst_error = std::max(worst_error, std::abs(margin - truth));
    const bool nodes_inside = std::abs(x(Quad::kYDot)) <= bound && std::abs(path.end(Quad::kYDot)) <= bound;
    if (nodes_inside && truth < -1e-3) {
      EXPECT_LT(margin, 0.0) << "trial " << trial << ": a peak between the nodes went unseen";
      ++peaks_caught;
    }
  }
  EXPECT_GT(peaks_caught, 20) << "the trials must include peaks between inside nodes";
  RecordProperty("worst_error", std::to_string(worst_error));
  std::printf("worst |margin - true| %.2e over 2000 intervals, %d peaks between inside nodes\n", worst_error,
              peaks_caught);
}

// Over several intervals the margin is the smallest interval's: one bad interval decides.
TEST(TrajectoryBounds, TheWorstIntervalDecides) {
  const TestWorld w;
  const double h = w.model.sample_time();
  State calm = State::Zero();
  calm(Quad::kYDot) = 1.0;
  const Input hover(w.plant.parameters().mass * w.plant.parameters().gravity, 0.0);
  State peaked = State::Zero();  // tilted forward near the bound, rotating back: ẏ peaks inside the interval
  peaked(Quad::kPhi) = -0.3;
  peaked(Quad::kYDot) = 2.99;
  peaked(Quad::kPhiDot) = 12.0;
  const DensePath calm_path = fly(w.plant, calm, hover, h), peaked_path = fly(w.plant, peaked, hover, h);
  ASSERT_GT(peaked_path.ydot_max, w.plant.parameters().lateral_speed_max) << "the peaked interval must leave X";
  Trajectory<testing::Model> t;
  t.states = {calm, calm_path.end, peaked, peaked_path.end};
  t.inputs = {hover, hover, hover};  // the middle interval is not a flight from calm_path.end: only its shape matters
  const double whole = inter_sample_state_margin(w.model, t);
  Trajectory<testing::Model> first;
  first.states = {calm, calm_path.end};
  first.inputs = {hover};
  EXPECT_GT(inter_sample_state_margin(w.model, first), 1.5);
  EXPECT_LT(whole, 0.0);
}

}  // namespace
}  // namespace fg::control
