#pragma once
// The dynamic safety margin Δ of (21): an N_FG-step prediction of the input-saturated PSC (21b)-(21c),
// the scaled distance of every predicted output to the boundary of Y (21d), and the terminal
// energy margin (21e) against E_max(v), the largest level set of E around x̄_v inside the locally
// linearised constraints (closed form, [23, (S10)]). Beyond the paper, the state bounds are checked
// between the samples too (inter_sample.h): the plant flies the whole interval, not its ends.
//
// Beyond the paper, a known region: where the map is what a sensor of radius ρ has seen, Assumption 6
// asks that obstacles appear only at the boundary of an invariant sensing region, which a fast
// vehicle with a short sensor breaks (without it, Fig. 3 with ρ = 2.5 m flies into obstacles
// discovered too late, with the paper's field as with ours). set_known_region(c, ρ) makes the ball around the
// position c where the map was sensed one more constraint of Y, in (21d) and in E_max (21e): an
// obstacle not in the map then lies farther than ρ + R_UAV from c, so no prediction that passed the
// check can meet it, now or when it is discovered later.
#include "common/control/governor/inter_sample.h"
#include "common/control/terminal_law.h"
#include "common/control/tuning.h"
#include "common/geometry/obstacle_map.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fg::control {

struct DsmParts {
  double value = 0.0;            // Δ = min(Δ_traj, Δ_TE) (21a)
  double trajectory = 0.0;       // Δ_traj (21d)
  double terminal_energy = 0.0;  // Δ_TE (21e)
  std::vector<double> inputs;    // per input: scaled margin to its bounds over the prediction
  std::vector<double> states;    // per state bound of the model
  double obstacles = 0.0;        // scaled clearance minus robustness margin
  double known_region = 0.0;     // scaled margin to the known region's boundary (+inf without one)
  double energy = 0.0;           // E(x(N_FG|k), v)
  double energy_max = 0.0;       // E_max(v)
  int critical_step = 0;         // prediction step i of the smallest Δ_traj term
};

template <class Model>
class DynamicSafetyMargin {
 public:
  static constexpr int NX = Model::kStates;
  static constexpr int NU = Model::kInputs;
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Reference = typename Model::Reference;
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  DynamicSafetyMargin(const TerminalLaw<Model>& law, const geometry::ObstacleMap& map, const GovernorTuning& tuning)
      : law_(&law), map_(&map), tuning_(tuning) {
    const auto& plant = law.model().continuous();
    lower_ = plant.input_lower();
    upper_ = plant.input_upper();
    // Denominators cᵀ P⁻¹ c of E_max for the input rows u = ū − K(x − x̄) (c = ∓K_jᵀ) and state rows.
    const auto& p_inv = law.cost_inverse();
    for (int j = 0; j < NU; ++j) input_metric_(j) = law.gain().row(j) * p_inv * law.gain().row(j).transpose();
    for (const auto& b : plant.state_bounds()) state_metric_.push_back(p_inv(b.index, b.index));
    // Obstacle rows nᵀ S (x − x̄): nᵀ (S P⁻¹ Sᵀ) n <= λ_max(S P⁻¹ Sᵀ) for unit n (used to prune).
    const auto s = plant.position_jacobian(plant.equilibrium_state(Reference::Zero()));
    position_metric_ = s * p_inv * s.transpose();
    position_metric_max_ = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(position_metric_).eigenvalues().maxCoeff();
  }

  // The known region (see above): a ball of `radius` about `centre`; a radius <= 0 removes it.
  void set_known_region(const Eigen::Vector3d& centre, double radius) {
    region_centre_ = centre;
    region_radius_ = radius;
  }
  bool has_known_region() const { return region_radius_ > 0.0; }
  // The known region's margin at a position, less the robustness margin (+inf without a region).
  double region_margin(const Eigen::Vector3d& position) const {
    if (!has_known_region()) return kInf;
    return region_radius_ - (position - region_centre_).norm() - tuning_.obstacle_margin;
  }

  // E_max(v): min over the constraints, linearised at x̄_v (obstacles: the tangent half-space at the
  // point nearest to v), of the signed squared P⁻¹-distance m|m| / (cᵀP⁻¹c), m = d − cᵀx̄_v.
  double energy_max(const Reference& v) const {
    const auto& plant = law_->model().continuous();
    const State x_eq = plant.equilibrium_state(v);
    const Input u_eq = plant.equilibrium_input(v);
    auto level = [](double margin, double metric) { return margin * std::abs(margin) / metric; };
    double e_max = kInf;
    for (int j = 0; j < NU; ++j) {
      if (input_metric_(j) <= 0.0) continue;  // the PSC does not act through this input
      e_max =
          std::min({e_max, level(upper_(j) - u_eq(j), input_metric_(j)), level(u_eq(j) - lower_(j), input_metric_(j))});
    }
    const auto& bounds = plant.state_bounds();
    for (std::size_t b = 0; b < bounds.size(); ++b) {
      const double value = x_eq(bounds[b].index);
      const double upper = bounds[b].upper - tuning_.state_bound_margin,
                   lower = bounds[b].lower + tuning_.state_bound_margin;
      e_max = std::min({e_max, level(upper - value, state_metric_[b]), level(value - lower, state_metric_[b])});
    }
    // Only obstacles with margin² / λ_max < e_max can lower it: margin < sqrt(e_max λ_max).
    const double reach = std::isfinite(e_max) && e_max > 0.0 ? std::sqrt(e_max * position_metric_max_) : 1e3;
    map_->within(plant.reference_position(v), tuning_.obstacle_margin + reach, nearby_);
    for (const auto& q : nearby_) {
      const double metric = q.gradient.dot(position_metric_ * q.gradient);
      e_max = std::min(e_max, level(q.distance - tuning_.obstacle_margin, metric));
    }
    if (has_known_region()) {  // the ball's tangent half-space at the point nearest to v
      const Eigen::Vector3d offset = plant.reference_position(v) - region_centre_;
      const Eigen::Vector3d n =
          offset.norm() > 1e-12 ? Eigen::Vector3d(-offset.normalized()) : Eigen::Vector3d::UnitX();
      e_max = std::min(e_max, level(region_margin(plant.reference_position(v)), n.dot(position_metric_ * n)));
    }
    return e_max;
  }

  // Δ(ξ, v) of (21) for the prediction starting at x(1|k) = start. With `prediction`, the
  // predicted states x(1..N_FG|k) are written to it (for plots and tests).
  DsmParts evaluate(const State& start, const Reference& v, std::vector<State>* prediction = nullptr) const {
    const auto& model = law_->model();
    const auto& plant = model.continuous();
    const State x_eq = plant.equilibrium_state(v);
    const Input u_eq = plant.equilibrium_input(v);
    const auto& bounds = plant.state_bounds();
    DsmParts parts;
    parts.inputs.assign(NU, kInf);
    parts.states.assign(bounds.size(), kInf);
    parts.obstacles = kInf;
    parts.known_region = kInf;
    parts.trajectory = kInf;
    if (prediction) prediction->assign(1, start);
    State x = start;
    const int steps = tuning_.prediction_steps;
    for (int i = 1; i < steps; ++i) {  // y(i|k), i ∈ [1, N_FG − 1] (21d)
      const Input u = law_->saturated(x, x_eq, u_eq);
      double worst = kInf;
      for (int j = 0; j < NU; ++j) {
        const double m = tuning_.input_margin_scale * std::min(u(j) - lower_(j), upper_(j) - u(j));
        parts.inputs[static_cast<std::size_t>(j)] = std::min(parts.inputs[static_cast<std::size_t>(j)], m);
        worst = std::min(worst, m);
      }
      const State x_next = model.step(x, u);  // x(i+1|k) = f_PS(x(i|k), v) (21c)
      if (!bounds.empty()) {
        // The state bounds over [t_i, t_i+1], u held: the range of each bounded state's Hermite cubic.
        const State rate = plant.derivative(x, u), rate_next = plant.derivative(x_next, u);
        for (std::size_t b = 0; b < bounds.size(); ++b) {
          const int s = bounds[b].index;
          const InterSampleRange range = hermite_range(x(s), rate(s), x_next(s), rate_next(s), model.sample_time());
          const double m =
              tuning_.state_margin_scale *
              (std::min(range.lower - bounds[b].lower, bounds[b].upper - range.upper) - tuning_.state_bound_margin);
          parts.states[b] = std::min(parts.states[b], m);
          worst = std::min(worst, m);
        }
      }
      if (map_->size() > 0) {
        const double m =
            tuning_.obstacle_margin_scale * (map_->min_distance(plant.position(x)) - tuning_.obstacle_margin);
        parts.obstacles = std::min(parts.obstacles, m);
        worst = std::min(worst, m);
      }
      if (has_known_region()) {
        const double m = tuning_.obstacle_margin_scale * region_margin(plant.position(x));
        parts.known_region = std::min(parts.known_region, m);
        worst = std::min(worst, m);
      }
      if (worst < parts.trajectory) {
        parts.trajectory = worst;
        parts.critical_step = i;
      }
      x = x_next;
      if (prediction) prediction->push_back(x);
    }
    parts.energy = law_->energy(x, x_eq);  // E(x(N_FG|k), v)
    parts.energy_max = energy_max(v);
    parts.terminal_energy = tuning_.terminal_energy_scale * (parts.energy_max - parts.energy);  // (21e)
    parts.value = std::min(parts.trajectory, parts.terminal_energy);                            // (21a)
    return parts;
  }

 private:
  const TerminalLaw<Model>* law_;
  const geometry::ObstacleMap* map_;
  GovernorTuning tuning_;
  Input lower_, upper_;
  Input input_metric_;
  std::vector<double> state_metric_;
  Eigen::Matrix3d position_metric_;
  double position_metric_max_ = 0.0;
  Eigen::Vector3d region_centre_ = Eigen::Vector3d::Zero();
  double region_radius_ = 0.0;                           // <= 0: no known region
  mutable std::vector<geometry::DistanceQuery> nearby_;  // scratch, reused between calls
};

}  // namespace fg::control
