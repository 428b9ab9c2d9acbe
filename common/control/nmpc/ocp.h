#pragma once
// The OCP (7) without the terminal set (8), in the form (28): quadratic stage and terminal costs
// around (x̄_v, ū_v) with P of the LQR (30), hard input bounds, and the state constraints of (27)
// (state bounds and obstacle clearance minus the robustness margin) softened by slacks of weight Rs.
// Obstacle rows come from the current map at every linearisation, so a new obstacle counts at the
// next solve. This header evaluates the NLP and linearises it into the QP (32)-(36).
#include "common/control/qp/qp_problem.h"
#include "common/control/terminal_law.h"
#include "common/control/tuning.h"
#include "common/geometry/obstacle_map.h"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fg::control::nmpc {

struct OcpSettings {
  int horizon = 5;                // N
  double obstacle_margin = 0.02;  // [m]
  double state_bound_margin = 0.01;
  double slack_weight = 1e6;     // Rs
  int obstacle_rows = 15;        // obstacle rows per stage: the nearest ones (the map's size if smaller)
  double obstacle_cutoff = 3.0;  // [m] obstacles farther than this from a node get an inactive row
};

template <class Model>
class Ocp {
 public:
  static constexpr int NX = Model::kStates;
  static constexpr int NU = Model::kInputs;
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Reference = typename Model::Reference;
  using Problem = qp::Problem<NX, NU>;

  Ocp(const TerminalLaw<Model>& law, const CostTuning& cost, const OcpSettings& settings)
      : law_(&law), settings_(settings) {
    q_.setZero();
    r_.setZero();
    for (int i = 0; i < NX; ++i) q_(i, i) = cost.state_weights[static_cast<std::size_t>(i)];
    for (int j = 0; j < NU; ++j) r_(j, j) = cost.input_weights[static_cast<std::size_t>(j)];
    settings_.slack_weight = cost.slack_weight;
    const auto& plant = law.model().continuous();
    lower_ = plant.input_lower();
    upper_ = plant.input_upper();
  }

  const OcpSettings& settings() const { return settings_; }
  const TerminalLaw<Model>& law() const { return *law_; }
  int horizon() const { return settings_.horizon; }
  // Soft rows per node: two per state bound, then the obstacle rows. Node 0 has them too (ξ_0 = x(k)
  // is fixed, so they are constant there: a slack absorbs what x(k) may violate).
  int soft_rows(const geometry::ObstacleMap& map) const {
    return 2 * static_cast<int>(law_->model().continuous().state_bounds().size()) +
           std::min(map.size(), settings_.obstacle_rows);
  }
  qp::Dimensions dimensions(const geometry::ObstacleMap& map) const {
    return qp::Dimensions::uniform(settings_.horizon, soft_rows(map));
  }

  // The soft constraint rows g(ξ) <= 0 at one node, with their gradients (rows of E).
  struct NodeConstraints {
    Eigen::VectorXd value;  // g(ξ_i)
    Eigen::Matrix<double, Eigen::Dynamic, NX, Eigen::RowMajor> gradient;
  };
  void node_constraints(const State& x, const geometry::ObstacleMap& map, NodeConstraints* out) const {
    const auto& plant = law_->model().continuous();
    const auto& bounds = plant.state_bounds();
    const int rows = soft_rows(map);
    out->value.setConstant(rows, -1.0);
    out->gradient.setZero(rows, NX);
    int row = 0;
    for (const auto& b : bounds) {
      out->value(row) = x(b.index) - (b.upper - settings_.state_bound_margin);  // x_i <= upper − margin
      out->gradient(row, b.index) = 1.0;
      ++row;
      out->value(row) = (b.lower + settings_.state_bound_margin) - x(b.index);  // x_i >= lower + margin
      out->gradient(row, b.index) = -1.0;
      ++row;
    }
    // Obstacles: margin − sd_j(p(ξ)) <= 0, gradient −∇sd_jᵀ ∂p/∂ξ (34); the nearest ones first.
    map.within(plant.position(x), settings_.obstacle_cutoff, nearby_);
    const auto jac = plant.position_jacobian(x);
    const int count = std::min(static_cast<int>(nearby_.size()), std::min(map.size(), settings_.obstacle_rows));
    for (int j = 0; j < count; ++j, ++row) {
      const auto& q = nearby_[static_cast<std::size_t>(j)];
      out->value(row) = settings_.obstacle_margin - q.distance;
      out->gradient.row(row) = -(q.gradient.transpose() * jac);
    }
  }

  // NLP objective of (7a) with the slacks at their optimum s = max(g, 0) for the given trajectory:
  // ‖ξ_N − x̄_v‖²_P + Σ ‖ξ_i − x̄_v‖²_Q + ‖μ_i − ū_v‖²_R + Σ Rs ‖max(g(ξ_i), 0)‖².
  double objective(const Trajectory<Model>& t, const Reference& v, const geometry::ObstacleMap& map) const {
    const auto& plant = law_->model().continuous();
    const State x_eq = plant.equilibrium_state(v);
    const Input u_eq = plant.equilibrium_input(v);
    const int n = settings_.horizon;
    double j = 0.0;
    for (int i = 0; i < n; ++i) {
      const State dx = t.states[static_cast<std::size_t>(i)] - x_eq;
      const Input du = t.inputs[static_cast<std::size_t>(i)] - u_eq;
      j += dx.dot(q_ * dx) + du.dot(r_ * du);
    }
    const State dxn = t.states.back() - x_eq;
    j += dxn.dot(law_->cost() * dxn);
    for (int i = 0; i <= n; ++i) {
      node_constraints(t.states[static_cast<std::size_t>(i)], map, &scratch_);
      j += settings_.slack_weight * scratch_.value.cwiseMax(0.0).squaredNorm();
    }
    return j;
  }

  // ‖ξ_0 − x‖₁ + Σ ‖f(ξ_i, μ_i) − ξ_{i+1}‖₁: the equality-constraint violation of (7b)-(7c).
  double dynamics_violation(const Trajectory<Model>& t, const State& x0) const {
    double v = (t.states.front() - x0).template lpNorm<1>();
    for (int i = 0; i < settings_.horizon; ++i)
      v += (law_->model().step(t.states[static_cast<std::size_t>(i)], t.inputs[static_cast<std::size_t>(i)]) -
            t.states[static_cast<std::size_t>(i) + 1])
               .template lpNorm<1>();
    return v;
  }

  // The QP (32) at the trajectory t: Gauss-Newton Hessian (35) of the quadratic costs, gradients
  // (36), dynamics linearised by (33), rows by (34), input bounds shifted to the deltas. With
  // `costates` (y_{i+1}, the multipliers of f(ξ_i, μ_i) − ξ_{i+1}, for i < N), each stage's Hessian
  // also holds the dynamics' curvature Σ_j y_{i+1,j} ∇²f_j (beyond Appendix A: without it the SQP
  // converges only linearly, the costates being ~1e4 here; docs/RESULTS.md, "convergence"), as it is
  // (kExact: the Lagrangian's, the QP may be non-convex) or projected onto the positive
  // semidefinite cone (kProjected: convex).
  enum class Curvature { kExact, kProjected };
  void linearize(const Trajectory<Model>& t, const State& x0, const Reference& v, const geometry::ObstacleMap& map,
                 Problem* qp, const std::vector<State>* costates = nullptr,
                 Curvature curvature = Curvature::kProjected) const {
    const auto& model = law_->model();
    const auto& plant = model.continuous();
    const State x_eq = plant.equilibrium_state(v);
    const Input u_eq = plant.equilibrium_input(v);
    const int n = settings_.horizon;
    qp->x0 = x0 - t.states.front();  // (32b): δξ_0 = x(k) − ξ̄_0
    for (int i = 0; i < n; ++i) {
      auto& stage = qp->stages[static_cast<std::size_t>(i)];
      const State& xi = t.states[static_cast<std::size_t>(i)];
      const Input& ui = t.inputs[static_cast<std::size_t>(i)];
      stage.Q = 2.0 * q_;  // (35)
      stage.R = 2.0 * r_;
      stage.S.setZero();
      if (costates) add_curvature(xi, ui, (*costates)[static_cast<std::size_t>(i)], curvature, &stage);
      stage.q = 2.0 * q_ * (xi - x_eq);  // (36)
      stage.r = 2.0 * r_ * (ui - u_eq);
      State fx;
      model.jacobians(xi, ui, &stage.A, &stage.B, &fx);  // (33)
      stage.d = fx - t.states[static_cast<std::size_t>(i) + 1];
      stage.lb = lower_ - ui;
      stage.ub = upper_ - ui;
      fill_rows(xi, map, &stage.E, &stage.c, &stage.rs);
    }
    auto& terminal = qp->terminal;
    terminal.Q = 2.0 * law_->cost();
    terminal.q = 2.0 * law_->cost() * (t.states.back() - x_eq);
    fill_rows(t.states.back(), map, &terminal.E, &terminal.c, &terminal.rs);
  }

  // A trajectory's worst constraint violation (0 if feasible): max(g) over its nodes and input bounds.
  double constraint_violation(const Trajectory<Model>& t, const geometry::ObstacleMap& map) const {
    double worst = 0.0;
    for (int i = 0; i <= settings_.horizon; ++i) {
      node_constraints(t.states[static_cast<std::size_t>(i)], map, &scratch_);
      if (scratch_.value.size() > 0) worst = std::max(worst, scratch_.value.maxCoeff());
    }
    for (const auto& u : t.inputs) worst = std::max({worst, (lower_ - u).maxCoeff(), (u - upper_).maxCoeff()});
    return worst;
  }

  const Eigen::Matrix<double, NX, NX>& state_weight() const { return q_; }
  const Eigen::Matrix<double, NU, NU>& input_weight() const { return r_; }
  const Input& input_lower() const { return lower_; }
  const Input& input_upper() const { return upper_; }

 private:
  // The stage Hessian [Q Sᵀ; S R] plus Σ y_j ∇²f_j; kProjected raises its eigenvalues below a floor
  // to it (the "project" convexification of acados; Verschueren et al., 2017): a convex QP whose
  // step is a descent direction of the merit function.
  template <class Stage>
  void add_curvature(const State& x, const Input& u, const State& costate, Curvature curvature, Stage* stage) const {
    using Joint = typename Model::JointMatrix;
    Joint h = law_->model().weighted_hessian(x, u, costate);
    h.template topLeftCorner<NX, NX>() += stage->Q;
    h.template bottomRightCorner<NU, NU>() += stage->R;
    h.template bottomLeftCorner<NU, NX>() += stage->S;
    h.template topRightCorner<NX, NU>() += stage->S.transpose();
    if (curvature == Curvature::kExact) {
      stage->Q = h.template topLeftCorner<NX, NX>();
      stage->R = h.template bottomRightCorner<NU, NU>();
      stage->S = h.template bottomLeftCorner<NU, NX>();
      return;
    }
    const Eigen::SelfAdjointEigenSolver<Joint> eigen(h);
    const double floor = kCurvatureFloor * std::max(1.0, eigen.eigenvalues().cwiseAbs().maxCoeff());
    const Joint projected =
        eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(floor).asDiagonal() * eigen.eigenvectors().transpose();
    stage->Q =
        0.5 * (projected.template topLeftCorner<NX, NX>() + projected.template topLeftCorner<NX, NX>().transpose());
    stage->R = 0.5 * (projected.template bottomRightCorner<NU, NU>() +
                      projected.template bottomRightCorner<NU, NU>().transpose());
    stage->S = projected.template bottomLeftCorner<NU, NX>();
  }
  static constexpr double kCurvatureFloor = 1e-9;

  template <class Rows>
  void fill_rows(const State& x, const geometry::ObstacleMap& map, Rows* e, Eigen::VectorXd* c,
                 Eigen::VectorXd* rs) const {
    node_constraints(x, map, &scratch_);
    *e = scratch_.gradient;  // soft rows E δξ + c <= s (32d)
    *c = scratch_.value;
    // ½ sᵀ diag(rs) s = Rs ‖s‖² of the objective: rs = 2 Rs.
    rs->setConstant(scratch_.value.size(), 2.0 * settings_.slack_weight);
  }

  const TerminalLaw<Model>* law_;
  OcpSettings settings_;
  Eigen::Matrix<double, NX, NX> q_;
  Eigen::Matrix<double, NU, NU> r_;
  Input lower_, upper_;
  mutable std::vector<geometry::DistanceQuery> nearby_;
  mutable NodeConstraints scratch_;
};

}  // namespace fg::control::nmpc
