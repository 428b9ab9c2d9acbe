#pragma once
// Which (margin, multiplier) pairs exist beyond the rows: finite input bounds, and s >= 0 of the
// soft rows that need it; and whether the rows of a stage involve u at all. A missing pair stays dormant in the iterate
// (multiplier 0; margin 1 for a bound) so that every stage keeps fixed-size vectors; the masks keep it out of every
// equation.
//
// s >= 0 is dropped for a soft row with sigma = 0 and rs > 0: min 1/2 rs s^2 over s >= row gives
// s = max(row, 0) without it, and keeping it would make the pair (s, lam_slack) of an inactive
// row doubly degenerate (both -> 0, s only like sqrt(mu)).
#include "common/control/qp/qp_problem.h"

#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace fg::control::qp {

template <int NX, int NU>
struct Masks {
  struct StageMasks {
    Vec<NU> has_lb = Vec<NU>::Zero();  // 1 where lb is finite, else 0
    Vec<NU> has_ub = Vec<NU>::Zero();
    Vec<NU> lb = Vec<NU>::Zero();  // lb where finite, else 0
    Vec<NU> ub = Vec<NU>::Zero();
    Eigen::VectorXd slack_bound;  // 1 where the soft row keeps s >= 0, else 0
    bool soft_on_u = false;       // L != 0 (else the u parts of the soft rows are skipped)
    bool hard_on_u = false;       // H != 0
  };
  std::vector<StageMasks> stages;  // 0..N (stage N has no bounds)
  int pairs = 0;                   // number of pairs above that exist

  explicit Masks(const Dimensions& dims) : stages(dims.soft_rows.size()) {
    for (std::size_t i = 0; i < stages.size(); ++i) stages[i].slack_bound = Eigen::VectorXd::Zero(dims.soft_rows[i]);
  }

  void assign(const Problem<NX, NU>& problem) {
    pairs = 0;
    const auto slack = [this](const Eigen::VectorXd& rs, const Eigen::VectorXd& sigma, Eigen::VectorXd& mask) {
      for (Eigen::Index j = 0; j < mask.size(); ++j) {
        const bool keep = sigma(j) > 0.0 || rs(j) == 0.0;
        mask(j) = keep ? 1.0 : 0.0;
        pairs += keep ? 1 : 0;
      }
    };
    for (std::size_t i = 0; i < problem.stages.size(); ++i) {
      const auto& stage = problem.stages[i];
      auto& m = stages[i];
      for (int j = 0; j < NU; ++j) {
        const bool lower = std::isfinite(stage.lb(j));
        const bool upper = std::isfinite(stage.ub(j));
        m.has_lb(j) = lower ? 1.0 : 0.0;
        m.has_ub(j) = upper ? 1.0 : 0.0;
        m.lb(j) = lower ? stage.lb(j) : 0.0;
        m.ub(j) = upper ? stage.ub(j) : 0.0;
        pairs += (lower ? 1 : 0) + (upper ? 1 : 0);
      }
      slack(stage.rs, stage.sigma, m.slack_bound);
      m.soft_on_u = (stage.L.array() != 0.0).any();
      m.hard_on_u = (stage.H.array() != 0.0).any();
    }
    slack(problem.terminal.rs, problem.terminal.sigma, stages.back().slack_bound);
  }
};

}  // namespace fg::control::qp
