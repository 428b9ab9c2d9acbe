#pragma once
// The closed loop in one process: a controller against the plant (26) integrated with RK4 substeps,
// every substep checked against the constraints of (27) on the ground-truth obstacle map.
#include "common/control/controller.h"
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

namespace fg::control {

struct TimedTarget {
  double time = 0.0;
  Eigen::Vector3d r = Eigen::Vector3d::Zero();  // world position
};

// Extremes of the constrained outputs on the finely sampled plant trajectory, and the number of
// substeps at which any constraint was violated (by more than a round-off tolerance).
struct SafetyTally {
  double min_clearance = std::numeric_limits<double>::infinity();
  std::vector<double> state_abs_max;       // per state bound: max |x_i|
  Eigen::VectorXd input_min, input_max;
  long violations = 0;
  long input_violations = 0;
  long state_violations = 0;
  long clearance_violations = 0;
  long samples = 0;
};

template <class Model>
struct SimulationStep {
  int k = 0;
  double t = 0.0;
  typename Model::State x;  // x(k) at t = k Ts
  typename Model::Input u;  // applied over [t, t + Ts)
  StepRecord record;
};

template <class Model>
struct SimulationResult {
  std::vector<SimulationStep<Model>> steps;
  SafetyTally safety;
};

struct SimulationOptions {
  double sample_time = 0.05;
  double duration = 0.0;
  int plant_substeps = 20;
  static constexpr double kTolerance = 1e-9;
  std::function<void(int k, int steps)> progress;  // called now and then; may be empty
};

template <class Model>
SimulationResult<Model> simulate(const typename Model::Plant& plant, Controller<Model>& controller,
                                 const geometry::ObstacleMap& truth, const typename Model::State& x0,
                                 const std::vector<TimedTarget>& targets, const SimulationOptions& options) {
  using State = typename Model::State;
  using Input = typename Model::Input;
  const Model fine(plant, options.sample_time / options.plant_substeps, 1);
  const Input lo = plant.input_lower(), hi = plant.input_upper();
  const auto& bounds = plant.state_bounds();
  SimulationResult<Model> out;
  SafetyTally& s = out.safety;
  s.state_abs_max.assign(bounds.size(), 0.0);
  s.input_min = Eigen::VectorXd::Constant(Model::kInputs, std::numeric_limits<double>::infinity());
  s.input_max = -s.input_min;
  const double tol = SimulationOptions::kTolerance;

  auto check_state = [&](const State& x, const Input& u) {
    ++s.samples;
    bool violated = false;
    for (std::size_t b = 0; b < bounds.size(); ++b) {
      const double value = x(bounds[b].index);
      s.state_abs_max[b] = std::max(s.state_abs_max[b], std::abs(value));
      if (value < bounds[b].lower - tol || value > bounds[b].upper + tol) {
        ++s.state_violations;
        violated = true;
      }
    }
    for (int j = 0; j < Model::kInputs; ++j)
      if (u(j) < lo(j) - tol || u(j) > hi(j) + tol) {
        ++s.input_violations;
        violated = true;
      }
    if (truth.size() > 0) {
      const double clearance = truth.min_distance(plant.position(x));
      s.min_clearance = std::min(s.min_clearance, clearance);
      if (clearance < -tol) {
        ++s.clearance_violations;
        violated = true;
      }
    }
    if (violated) ++s.violations;
  };

  const int steps = static_cast<int>(std::floor(options.duration / options.sample_time + 1e-9));
  out.steps.reserve(static_cast<std::size_t>(steps) + 1);
  controller.reset(x0);
  State x = x0;
  std::size_t target = 0;
  for (int k = 0; k <= steps; ++k) {
    const double t = k * options.sample_time;
    while (target + 1 < targets.size() && targets[target + 1].time <= t + 1e-9) ++target;
    SimulationStep<Model> step;
    step.k = k;
    step.t = t;
    step.x = x;
    step.u = controller.step(k, x, targets.empty() ? plant.position(x0) : targets[target].r, step.record);
    for (int j = 0; j < Model::kInputs; ++j) {
      s.input_min(j) = std::min(s.input_min(j), step.u(j));
      s.input_max(j) = std::max(s.input_max(j), step.u(j));
    }
    out.steps.push_back(step);
    if (k == steps) {
      check_state(x, step.u);
      break;
    }
    for (int sub = 0; sub < options.plant_substeps; ++sub) {  // zero-order hold over [t, t + Ts)
      check_state(x, step.u);
      x = fine.step(x, step.u);
    }
    if (!x.allFinite()) break;
    if (options.progress && (k % 50 == 0)) options.progress(k, steps);
  }
  if (options.progress) options.progress(steps, steps);
  return out;
}

}  // namespace fg::control
