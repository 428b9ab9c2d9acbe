#pragma once
// The auxiliary-reference guess of Algorithm 1, lines 12-18, and the κ schedule (lines 8, 18, 29, 35).
#include "common/control/tuning.h"

#include <Eigen/Core>

#include <algorithm>

namespace fg::control {

struct KappaSchedule {
  double initial, rate, min, max;
  explicit KappaSchedule(const GovernorTuning& t)
      : initial(t.kappa_initial), rate(t.kappa_rate), min(t.kappa_min), max(t.kappa_max) {}
  double shrink(double kappa) const { return std::max(rate * kappa, min); }  // lines 18, 35
  double grow(double kappa) const { return std::min(kappa / rate, max); }    // line 29
};

struct ReferenceGuess {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  bool admissible = false;  // v ∈ V_δ (line 19)
  int iterations = 0;       // l used
  double kappa = 0.0;       // κ(k) after the loop
};

// Lines 12-18: v(k) = v(k−1) + min(‖κ Ts v̇‖, ‖r − v(k−1)‖) v̇ / max(‖v̇‖, η) with v̇ = Δ⁺ ρ; the
// printed line 14 is garbled, this is the step the proof (case 1-A) describes: capped so that v
// never overshoots r. κ shrinks until the guess is statically admissible or l̄ tries are spent.
// `shape_step(v(k−1), step)` may change line 14's step before line 15 tests it (the identity is the
// paper's; FeasibleStepProjection goes beyond it).
template <class IsAdmissible, class ShapeStep>
ReferenceGuess guess_reference(const Eigen::Vector3d& v_previous, const Eigen::Vector3d& r, double dsm_plus,
                               const Eigen::Vector3d& rho, double kappa, const GovernorTuning& tuning,
                               const KappaSchedule& schedule, IsAdmissible&& is_admissible, ShapeStep&& shape_step) {
  ReferenceGuess guess;
  const Eigen::Vector3d v_dot = dsm_plus * rho;  // line 13, (19)
  const double step_cap = (r - v_previous).norm();
  for (int l = 0; l < tuning.static_iterations; ++l) {
    guess.iterations = l + 1;
    const double step = std::min(kappa * tuning.sample_time * v_dot.norm(), step_cap);
    const Eigen::Vector3d line_14 = step * v_dot / std::max(v_dot.norm(), tuning.nf_smoothing);  // line 14
    guess.v = v_previous + shape_step(v_previous, line_14);
    guess.admissible = is_admissible(guess.v);
    if (guess.admissible) break;     // lines 15-16
    kappa = schedule.shrink(kappa);  // line 18
  }
  guess.kappa = kappa;
  return guess;
}

// The paper's lines 12-18, line 14's step as printed.
template <class IsAdmissible>
ReferenceGuess guess_reference(const Eigen::Vector3d& v_previous, const Eigen::Vector3d& r, double dsm_plus,
                               const Eigen::Vector3d& rho, double kappa, const GovernorTuning& tuning,
                               const KappaSchedule& schedule, IsAdmissible&& is_admissible) {
  return guess_reference(v_previous, r, dsm_plus, rho, kappa, tuning, schedule, is_admissible,
                         [](const Eigen::Vector3d&, const Eigen::Vector3d& step) { return step; });
}

}  // namespace fg::control
