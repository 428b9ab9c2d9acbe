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
  std::vector<double> state_abs_max;  // per state bound: max |x_i|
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
  std::function<void(int k, int steps)> progress;  // called now and then; may be empty
  // Called with the vehicle's position before each control step (a sensor updating the map the
  // controller knows); may be empty.
  std::function<void(const Eigen::Vector3d& position)> sense;
};

// Checks states and inputs against the constraints of (27) on the ground-truth map, one sample at a
// time, and keeps the tally. The in-process simulator, the plant service and the report of a
// distributed run all count violations with this one class.
template <class Model>
class SafetyChecker {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  static constexpr double kTolerance = 1e-9;

  SafetyChecker(const typename Model::Plant& plant, const geometry::ObstacleMap& truth)
      : plant_(&plant), truth_(&truth), lower_(plant.input_lower()), upper_(plant.input_upper()) {
    tally_.state_abs_max.assign(plant.state_bounds().size(), 0.0);
    tally_.input_min = Eigen::VectorXd::Constant(Model::kInputs, std::numeric_limits<double>::infinity());
    tally_.input_max = -tally_.input_min;
  }

  // One sample of the finely sampled trajectory: x with the input u held at it.
  void check(const State& x, const Input& u) {
    SafetyTally& s = tally_;
    ++s.samples;
    bool violated = false;
    const auto& bounds = plant_->state_bounds();
    for (std::size_t b = 0; b < bounds.size(); ++b) {
      const double value = x(bounds[b].index);
      s.state_abs_max[b] = std::max(s.state_abs_max[b], std::abs(value));
      if (value < bounds[b].lower - kTolerance || value > bounds[b].upper + kTolerance) {
        ++s.state_violations;
        violated = true;
      }
    }
    for (int j = 0; j < Model::kInputs; ++j)
      if (u(j) < lower_(j) - kTolerance || u(j) > upper_(j) + kTolerance) {
        ++s.input_violations;
        violated = true;
      }
    if (truth_->size() > 0) {
      const double clearance = truth_->min_distance(plant_->position(x));
      s.min_clearance = std::min(s.min_clearance, clearance);
      if (clearance < -kTolerance) {
        ++s.clearance_violations;
        violated = true;
      }
    }
    if (violated) ++s.violations;
  }

  // The applied input of one control step (its extremes are reported).
  void applied(const Input& u) {
    for (int j = 0; j < Model::kInputs; ++j) {
      tally_.input_min(j) = std::min(tally_.input_min(j), u(j));
      tally_.input_max(j) = std::max(tally_.input_max(j), u(j));
    }
  }

  const SafetyTally& tally() const { return tally_; }

 private:
  const typename Model::Plant* plant_;
  const geometry::ObstacleMap* truth_;
  Input lower_, upper_;
  SafetyTally tally_;
};

// One sample period of the plant under the zero-order hold of u, integrated with `substeps` RK4
// steps of `fine`, every substep's start checked. Returns x((k + 1) Ts).
template <class Model>
typename Model::State integrate_sample(const Model& fine, int substeps, typename Model::State x,
                                       const typename Model::Input& u, SafetyChecker<Model>* checker) {
  for (int sub = 0; sub < substeps; ++sub) {
    if (checker) checker->check(x, u);
    x = fine.step(x, u);
  }
  return x;
}

template <class Model>
SimulationResult<Model> simulate(const typename Model::Plant& plant, Controller<Model>& controller,
                                 const geometry::ObstacleMap& truth, const typename Model::State& x0,
                                 const std::vector<TimedTarget>& targets, const SimulationOptions& options) {
  using State = typename Model::State;
  const Model fine(plant, options.sample_time / options.plant_substeps, 1);
  SimulationResult<Model> out;
  SafetyChecker<Model> checker(plant, truth);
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
    if (options.sense) options.sense(plant.position(x));
    step.u = controller.step(k, x, targets.empty() ? plant.position(x0) : targets[target].r, step.record);
    checker.applied(step.u);
    out.steps.push_back(step);
    if (k == steps) {
      checker.check(x, step.u);
      break;
    }
    x = integrate_sample(fine, options.plant_substeps, x, step.u, &checker);
    if (!x.allFinite()) break;
    if (options.progress && (k % 50 == 0)) options.progress(k, steps);
  }
  if (options.progress) options.progress(steps, steps);
  out.safety = checker.tally();
  return out;
}

}  // namespace fg::control
