#pragma once
// Checks of a Problem before it is solved.
#include "common/control/qp/qp_problem.h"
#include "common/control/qp/qp_types.h"

#include <Eigen/Core>

#include <cmath>

namespace fg::control::qp {

// kInvalidInput: sizes that differ from dims, lb > ub (or lb = +inf, ub = -inf), rs < 0 or
// sigma < 0. kNumericalFailure: a NaN anywhere or an infinite entry outside lb, ub.
// kSolved otherwise.
template <int NX, int NU>
Status validate(const Problem<NX, NU>& p, const Dimensions& dims) {
  if (!dims.valid() || p.horizon() != dims.horizon()) return Status::kInvalidInput;
  const auto rows_match = [](Eigen::Index rows, const auto&... parts) { return ((parts.rows() == rows) && ...); };
  for (int i = 0; i <= dims.horizon(); ++i) {
    const Eigen::Index soft = dims.soft_rows[static_cast<std::size_t>(i)];
    const Eigen::Index hard = dims.hard_rows[static_cast<std::size_t>(i)];
    if (i < dims.horizon()) {
      const auto& st = p.stages[static_cast<std::size_t>(i)];
      if (!rows_match(soft, st.E, st.L, st.c, st.rs, st.sigma) || !rows_match(hard, st.G, st.H, st.h)) {
        return Status::kInvalidInput;
      }
    } else {
      const auto& tn = p.terminal;
      if (!rows_match(soft, tn.E, tn.c, tn.rs, tn.sigma) || !rows_match(hard, tn.G, tn.h)) return Status::kInvalidInput;
    }
  }
  const auto finite = [](const auto&... parts) { return (parts.allFinite() && ...); };
  bool all_finite = finite(p.x0, p.terminal.Q, p.terminal.q, p.terminal.E, p.terminal.c, p.terminal.rs,
                           p.terminal.sigma, p.terminal.G, p.terminal.h);
  for (const auto& st : p.stages) {
    all_finite =
        all_finite &&
        finite(st.Q, st.S, st.R, st.q, st.r, st.A, st.B, st.d, st.E, st.L, st.c, st.rs, st.sigma, st.G, st.H, st.h) &&
        !st.lb.hasNaN() && !st.ub.hasNaN();
  }
  if (!all_finite) return Status::kNumericalFailure;
  const auto nonnegative = [](const Eigen::VectorXd& v) { return v.size() == 0 || v.minCoeff() >= 0.0; };
  if (!nonnegative(p.terminal.rs) || !nonnegative(p.terminal.sigma)) return Status::kInvalidInput;
  for (const auto& st : p.stages) {
    if (!nonnegative(st.rs) || !nonnegative(st.sigma)) return Status::kInvalidInput;
    for (int j = 0; j < NU; ++j) {
      if (st.lb(j) > st.ub(j) || st.lb(j) == std::numeric_limits<double>::infinity() ||
          st.ub(j) == -std::numeric_limits<double>::infinity()) {
        return Status::kInvalidInput;
      }
    }
  }
  return Status::kSolved;
}

}  // namespace fg::control::qp
