#pragma once
// Which input bounds are finite. Infinite bounds keep a dormant (margin 1, multiplier 0) pair so
// that every stage has fixed-size bound vectors; the masks keep those pairs out of every equation.
#include "common/control/qp/qp_problem.h"

#include <cmath>
#include <vector>

namespace fg::control::qp {

template <int NX, int NU>
struct FiniteBounds {
  struct StageBounds {
    Vec<NU> has_lb = Vec<NU>::Zero();  // 1 where lb is finite, else 0
    Vec<NU> has_ub = Vec<NU>::Zero();
    Vec<NU> lb = Vec<NU>::Zero();      // lb where finite, else 0
    Vec<NU> ub = Vec<NU>::Zero();
  };
  std::vector<StageBounds> stages;  // 0..N (stage N has none)
  int count = 0;                    // number of finite bounds

  explicit FiniteBounds(int horizon) : stages(static_cast<std::size_t>(horizon) + 1) {}

  void assign(const Problem<NX, NU>& problem) {
    count = 0;
    for (std::size_t i = 0; i < problem.stages.size(); ++i) {
      const auto& stage = problem.stages[i];
      auto& b = stages[i];
      for (int j = 0; j < NU; ++j) {
        const bool lower = std::isfinite(stage.lb(j));
        const bool upper = std::isfinite(stage.ub(j));
        b.has_lb(j) = lower ? 1.0 : 0.0;
        b.has_ub(j) = upper ? 1.0 : 0.0;
        b.lb(j) = lower ? stage.lb(j) : 0.0;
        b.ub(j) = upper ? stage.ub(j) : 0.0;
        count += (lower ? 1 : 0) + (upper ? 1 : 0);
      }
    }
  }
};

}  // namespace fg::control::qp
