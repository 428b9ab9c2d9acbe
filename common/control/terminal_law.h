#pragma once
// The pre-stabilising control (PSC) law (29) with its LQR gain and cost (30), the closed-loop
// terminal dynamics f_PS (10) with input saturation, the Lyapunov function E of (21e), and POSS (16)-(17).
#include "common/control/lqr.h"
#include "common/control/tuning.h"

#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <vector>

namespace fg::control {

template <class Model>
class TerminalLaw {
 public:
  static constexpr int NX = Model::kStates;
  static constexpr int NU = Model::kInputs;
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Reference = typename Model::Reference;
  using Gain = Eigen::Matrix<double, NU, NX>;
  using StateMatrix = Eigen::Matrix<double, NX, NX>;

  // K, P of the discrete LQR for the model linearised at the equilibrium of `v` (30), with
  // weights Q and (scale · R) (Fig. 5 rescales R of the terminal law only).
  TerminalLaw(const Model& model, const CostTuning& cost, const Reference& v) : model_(&model) {
    if (static_cast<int>(cost.state_weights.size()) != NX || static_cast<int>(cost.input_weights.size()) != NU)
      throw std::invalid_argument("cost weights: expected " + std::to_string(NX) + " state and " + std::to_string(NU) +
                                  " input weights");
    StateMatrix q = StateMatrix::Zero();
    Eigen::Matrix<double, NU, NU> r = Eigen::Matrix<double, NU, NU>::Zero();
    for (int i = 0; i < NX; ++i) q(i, i) = cost.state_weights[static_cast<std::size_t>(i)];
    for (int j = 0; j < NU; ++j)
      r(j, j) = cost.terminal_input_weight_scale * cost.input_weights[static_cast<std::size_t>(j)];
    StateMatrix a;
    Eigen::Matrix<double, NX, NU> b;
    const auto& plant = model.continuous();
    model.jacobians(plant.equilibrium_state(v), plant.equilibrium_input(v), &a, &b);
    lqr_ = solve_dare<NX, NU>(a, b, q, r);
    p_inverse_ = lqr_.P.inverse();
    lower_ = plant.input_lower();
    upper_ = plant.input_upper();
  }

  const Model& model() const { return *model_; }
  const Gain& gain() const { return lqr_.K; }
  const StateMatrix& cost() const { return lqr_.P; }
  const StateMatrix& cost_inverse() const { return p_inverse_; }
  const LqrSolution<NX, NU>& lqr() const { return lqr_; }

  // (29): u = ū_v + K(x̄_v − x), before saturation.
  Input unsaturated(const State& x, const State& x_eq, const Input& u_eq) const { return u_eq + lqr_.K * (x_eq - x); }
  // (29) saturated to the input bounds (the PSC of the DSM prediction).
  Input saturated(const State& x, const State& x_eq, const Input& u_eq) const {
    return unsaturated(x, x_eq, u_eq).cwiseMax(lower_).cwiseMin(upper_);
  }
  Input operator()(const State& x, const Reference& v) const {
    const auto& plant = model_->continuous();
    return saturated(x, plant.equilibrium_state(v), plant.equilibrium_input(v));
  }
  // (10): x⁺ = f(x, κ_PSC(x, v)).
  State closed_loop_step(const State& x, const Reference& v) const { return model_->step(x, (*this)(x, v)); }
  // E(x, v) = (x − x̄_v)ᵀ P (x − x̄_v), the Lyapunov function of (21e), (22).
  double energy(const State& x, const State& x_eq) const { return (x - x_eq).dot(lqr_.P * (x - x_eq)); }

 private:
  const Model* model_;
  LqrSolution<NX, NU> lqr_;
  StateMatrix p_inverse_;
  Input lower_, upper_;
};

// An N-step state/input trajectory ξ(0..N), μ(0..N−1) of the NMPC (or its POSS shift).
template <class Model>
struct Trajectory {
  std::vector<typename Model::State> states;
  std::vector<typename Model::Input> inputs;
  int horizon() const { return static_cast<int>(inputs.size()); }
};

// POSS (16)-(17): drop the first node, pad with one step of the PSC from ξ(N) under v.
template <class Model>
Trajectory<Model> poss(const Trajectory<Model>& previous, const TerminalLaw<Model>& law,
                       const typename Model::Reference& v) {
  const int n = previous.horizon();
  if (n < 1 || static_cast<int>(previous.states.size()) != n + 1)
    throw std::invalid_argument("POSS: trajectory must have N >= 1 inputs and N + 1 states");
  Trajectory<Model> shifted;
  shifted.states.assign(previous.states.begin() + 1, previous.states.end());  // ξ(i|k) = ξ(i+1|k−1)
  shifted.inputs.assign(previous.inputs.begin() + 1, previous.inputs.end());  // μ(i|k) = μ(i+1|k−1)
  const auto pad_input = law(previous.states.back(), v);                      // κ_PSC(ξ(N|k−1), v) (17)
  shifted.inputs.push_back(pad_input);
  shifted.states.push_back(law.model().step(previous.states.back(), pad_input));  // f_PS(ξ(N|k−1), v) (16)
  return shifted;
}

}  // namespace fg::control
