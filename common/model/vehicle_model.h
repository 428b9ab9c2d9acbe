#pragma once
// The interface every vehicle model offers to the governor and the NMPC (common/control only ever
// sees this): a continuous-time model C, discretised by DiscreteModel<C> (RK4 over Ts, exact
// Jacobians by Eigen's forward AutoDiff through the integrator).
//
// A continuous-time model C provides
//   static constexpr int kStates, kInputs, kReference;          // n_x, n_u, n_v (= n_z)
//   template <class S> Eigen::Matrix<S, kStates, 1>
//       derivative(const Eigen::Matrix<S, kStates, 1>& x, const Eigen::Matrix<S, kInputs, 1>& u) const;
//   State equilibrium_state(const Reference& v) const;           // m_x (3a)
//   Input equilibrium_input(const Reference& v) const;           // m_u (3b)
//   Reference equilibrium_output(const Reference& v) const;      // m_z (3c)
//   Reference reference_of_state(const State& x) const;          // m_x^{-1} (Alg.1 line 2)
//   Eigen::Vector3d position(const State& x) const;              // centre of the collision shape
//   Eigen::Matrix<double, 3, kStates> position_jacobian(const State& x) const;
//   Eigen::Vector3d reference_position(const Reference& v) const;  // where m_x(v) puts the shape
//   Reference reference_from_position(const Eigen::Vector3d& p) const;  // its inverse
//   Input input_lower(), input_upper() const;                    // hard input bounds of (27)
//   const std::vector<StateBound>& state_bounds() const;         // box constraints on states of (27)
//   double collision_radius() const;
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <stdexcept>
#include <string>
#include <utility>

namespace fg::model {

// lower <= x[index] <= upper, one of the constrained outputs of (27) (e.g. |ẏ| <= ẏ_max).
struct StateBound {
  int index = 0;
  double lower = 0.0;
  double upper = 0.0;
  std::string name;
};

template <class Continuous>
class DiscreteModel {
 public:
  using Plant = Continuous;
  static constexpr int kStates = Continuous::kStates;
  static constexpr int kInputs = Continuous::kInputs;
  static constexpr int kReference = Continuous::kReference;
  using State = Eigen::Matrix<double, kStates, 1>;
  using Input = Eigen::Matrix<double, kInputs, 1>;
  using Reference = Eigen::Matrix<double, kReference, 1>;
  using StateMatrix = Eigen::Matrix<double, kStates, kStates>;
  using InputMatrix = Eigen::Matrix<double, kStates, kInputs>;

  DiscreteModel(Continuous continuous, double sample_time, int substeps)
      : continuous_(std::move(continuous)), sample_time_(sample_time), substeps_(substeps) {
    if (!(sample_time > 0.0) || substeps < 1)
      throw std::invalid_argument("DiscreteModel: sample time must be > 0 and substeps >= 1");
  }

  const Continuous& continuous() const { return continuous_; }
  double sample_time() const { return sample_time_; }
  int substeps() const { return substeps_; }

  // f of (1a): x(k+1) = f(x(k), u(k)), classic RK4 over Ts in `substeps` equal steps, u held.
  State step(const State& x, const Input& u) const { return integrate<double>(x, u); }

  // A = ∂f/∂x, B = ∂f/∂u at (x, u) (33), exact derivatives of the RK4 map by forward AutoDiff.
  using JointMatrix = Eigen::Matrix<double, kStates + kInputs, kStates + kInputs>;

  // Σ_j λ_j ∇²f_j(x, u) over z = (x, u): the dynamics' part of the Hessian of the SQP's Lagrangian
  // (beyond Appendix A's Gauss-Newton Hessian, which leaves it out), exact, by forward-over-forward
  // AutoDiff through the integrator.
  JointMatrix weighted_hessian(const State& x, const Input& u, const State& lambda) const {
    constexpr int kJoint = kStates + kInputs;
    using Inner = Eigen::AutoDiffScalar<Eigen::Matrix<double, kJoint, 1>>;
    using Outer = Eigen::AutoDiffScalar<Eigen::Matrix<Inner, kJoint, 1>>;
    auto variable = [](double value, int index) {
      Outer out(Inner(value, kJoint, index));
      for (int k = 0; k < kJoint; ++k)
        out.derivatives()(k) = Inner(k == index ? 1.0 : 0.0, Eigen::Matrix<double, kJoint, 1>::Zero());
      return out;
    };
    Eigen::Matrix<Outer, kStates, 1> xd;
    Eigen::Matrix<Outer, kInputs, 1> ud;
    for (int i = 0; i < kStates; ++i) xd(i) = variable(x(i), i);
    for (int j = 0; j < kInputs; ++j) ud(j) = variable(u(j), kStates + j);
    const Eigen::Matrix<Outer, kStates, 1> next = integrate<Outer>(xd, ud);
    Outer weighted(0.0);
    for (int i = 0; i < kStates; ++i) weighted += Outer(lambda(i)) * next(i);
    JointMatrix h;
    for (int k = 0; k < kJoint; ++k) h.row(k) = weighted.derivatives()(k).derivatives().transpose();
    return 0.5 * (h + h.transpose());
  }

  void jacobians(const State& x, const Input& u, StateMatrix* a, InputMatrix* b, State* fx = nullptr) const {
    using Derivatives = Eigen::Matrix<double, kStates + kInputs, 1>;
    using Dual = Eigen::AutoDiffScalar<Derivatives>;
    Eigen::Matrix<Dual, kStates, 1> xd;
    Eigen::Matrix<Dual, kInputs, 1> ud;
    for (int i = 0; i < kStates; ++i) xd(i) = Dual(x(i), kStates + kInputs, i);
    for (int j = 0; j < kInputs; ++j) ud(j) = Dual(u(j), kStates + kInputs, kStates + j);
    const Eigen::Matrix<Dual, kStates, 1> next = integrate<Dual>(xd, ud);
    for (int i = 0; i < kStates; ++i) {
      a->row(i) = next(i).derivatives().template head<kStates>().transpose();
      b->row(i) = next(i).derivatives().template tail<kInputs>().transpose();
      if (fx) (*fx)(i) = next(i).value();
    }
  }

 private:
  template <class S>
  Eigen::Matrix<S, kStates, 1> integrate(const Eigen::Matrix<S, kStates, 1>& x0,
                                         const Eigen::Matrix<S, kInputs, 1>& u) const {
    // The constants in S: Eigen multiplies a vector of nested AutoDiff scalars by its own scalar only.
    const double step = sample_time_ / substeps_;
    const S h(step), half_h(0.5 * step), sixth_h(step / 6.0), two(2.0);
    Eigen::Matrix<S, kStates, 1> x = x0;
    for (int s = 0; s < substeps_; ++s) {
      const Eigen::Matrix<S, kStates, 1> k1 = continuous_.derivative(x, u);
      const Eigen::Matrix<S, kStates, 1> k2 = continuous_.derivative(Eigen::Matrix<S, kStates, 1>(x + half_h * k1), u);
      const Eigen::Matrix<S, kStates, 1> k3 = continuous_.derivative(Eigen::Matrix<S, kStates, 1>(x + half_h * k2), u);
      const Eigen::Matrix<S, kStates, 1> k4 = continuous_.derivative(Eigen::Matrix<S, kStates, 1>(x + h * k3), u);
      x += sixth_h * (k1 + two * k2 + two * k3 + k4);
    }
    return x;
  }

  Continuous continuous_;
  double sample_time_;
  int substeps_;
};

}  // namespace fg::model
