// Random stage-structured QPs (NX = 6, NU = 2, the NMPC's size), N = 1..60, with and without active
// bounds and slacks: the structured solver returns with relative KKT residuals <= 1e-8 (its own
// and an independent evaluation) and agrees to 1e-6 with the dense reference, whose polished point
// is itself checked to meet the KKT conditions to 1e-12; infeasible QPs are reported infeasible.
#include "common/control/qp/ipm_solver.h"
#include "tests/unit/qp/dense_reference.h"
#include "tests/unit/qp/qp_test_problems.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

namespace fg::control::qp::testing {
namespace {

constexpr int kNx = 6;
constexpr int kNu = 2;

enum class Kind { kFree, kBounds, kSoft, kStateSoft, kAll, kSingularQ };

struct Case {
  int horizon;
  Kind kind;
  unsigned seed;
};

std::string kind_name(Kind kind) {
  switch (kind) {
    case Kind::kFree:
      return "free";
    case Kind::kBounds:
      return "bounds";
    case Kind::kSoft:
      return "soft";
    case Kind::kStateSoft:
      return "state_soft";
    case Kind::kAll:
      return "all";
    case Kind::kSingularQ:
      return "singular_Q";
  }
  return "?";
}

RandomQpOptions options(const Case& c) {
  RandomQpOptions o;
  o.horizon = c.horizon;
  o.soft_rows = c.horizon <= 20 ? 17 : 3;  // 17 rows: the NMPC's; fewer keeps the dense solve short
  o.active_soft = false;
  switch (c.kind) {
    case Kind::kFree:
      break;
    case Kind::kBounds:
      o.bound = 0.3;
      break;
    case Kind::kSoft:
      o.active_soft = true;
      break;
    case Kind::kStateSoft:
      o.active_soft = true;
      o.soft_on_u = false;
      o.linear_slack_cost = false;
      o.bound = 0.5;
      break;
    case Kind::kAll:
      o.active_soft = true;
      o.bound = 0.3;
      o.some_infinite_bounds = true;
      o.hard_rows = 2;
      break;
    case Kind::kSingularQ:
      o.active_soft = true;
      o.bound = 0.3;
      o.singular_Q = true;
      break;
  }
  return o;
}

// What each kind claims about the solution: +1 some active, 0 none, -1 no claim.
int claims_active_bounds(Kind kind) {
  switch (kind) {
    case Kind::kFree:
    case Kind::kSoft:
      return 0;  // no bounds
    case Kind::kBounds:
    case Kind::kStateSoft:
    case Kind::kAll:
      return 1;
    case Kind::kSingularQ:
      return -1;
  }
  return -1;
}
int claims_positive_slacks(Kind kind) { return kind == Kind::kFree || kind == Kind::kBounds ? 0 : 1; }

// The acceptance line's numbers.
constexpr double kKktTolerance = 1e-8;         // relative KKT residual at return
constexpr double kMatchTolerance = 1e-6;       // solution against the dense reference, relative
constexpr double kReferenceTolerance = 1e-12;  // KKT residual of the polished dense reference

// Solves p with the structured solver (cold start, default settings: 25 iterations at most) and
// checks it against the dense reference: returns the solution for further claims.
Solution<kNx, kNu> solve_and_compare(const Problem<kNx, kNu>& p) {
  IpmSolver<kNx, kNu> solver(p.dimensions());
  Solution<kNx, kNu> sol(p.dimensions());
  const Status status = solver.solve(p, &sol);
  EXPECT_EQ(status, Status::kSolved) << to_string(status) << " after " << sol.iterations << " iterations";
  EXPECT_LE(sol.iterations, 25);
  EXPECT_LE(sol.residuals.stationarity, kKktTolerance);
  EXPECT_LE(sol.residuals.dynamics, kKktTolerance);
  EXPECT_LE(sol.residuals.inequality, kKktTolerance);
  EXPECT_LE(sol.residuals.complementarity, kKktTolerance);

  const KktError e = kkt_error(p, sol);
  EXPECT_LE(e.stationarity, kKktTolerance);
  EXPECT_LE(e.primal, kKktTolerance);
  EXPECT_LE(e.dual_sign, 0.0);
  EXPECT_LE(e.complementarity, kKktTolerance);

  DenseLayout layout;
  const DenseQp dense = to_dense(p, &layout);
  const DenseResult ref = solve_dense(dense, kReferenceTolerance);
  EXPECT_TRUE(ref.converged) << "dense reference: KKT residual " << ref.kkt;
  if (!ref.converged) return sol;
  const double scale = 1.0 + ref.z.lpNorm<Eigen::Infinity>();
  double diff = 0.0;
  const int n = p.horizon();
  for (int i = 0; i <= n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    diff = std::max(diff, (sol.x[k] - ref.z.segment<kNx>(layout.x[k])).lpNorm<Eigen::Infinity>());
    if (sol.s[k].size() > 0) {
      diff = std::max(diff, (sol.s[k] - ref.z.segment(layout.s[k], sol.s[k].size())).lpNorm<Eigen::Infinity>());
    }
    if (i < n) diff = std::max(diff, (sol.u[k] - ref.z.segment<kNu>(layout.u[k])).lpNorm<Eigen::Infinity>());
  }
  std::printf("[ result   ] %d iterations, KKT %.1e, |z - z_ref| / (1 + |z_ref|) = %.1e\n", sol.iterations,
              std::max({sol.residuals.stationarity, sol.residuals.dynamics, sol.residuals.inequality,
                        sol.residuals.complementarity}),
              diff / scale);
  EXPECT_LE(diff / scale, kMatchTolerance) << "after " << sol.iterations << " iterations";
  EXPECT_NEAR(cost(p, sol), ref.objective, kKktTolerance * (1.0 + std::abs(ref.objective)));
  EXPECT_NEAR(sol.objective, ref.objective, kKktTolerance * (1.0 + std::abs(ref.objective)));
  return sol;
}

class RandomQp : public ::testing::TestWithParam<Case> {};

TEST_P(RandomQp, MeetsKktAndMatchesDenseReference) {
  const Case& c = GetParam();
  std::printf("[ seed     ] %u (N = %d, %s)\n", c.seed, c.horizon, kind_name(c.kind).c_str());
  SCOPED_TRACE("seed " + std::to_string(c.seed));
  const auto p = random_qp<kNx, kNu>(c.seed, options(c));
  const Solution<kNx, kNu> sol = solve_and_compare(p);
  ASSERT_EQ(sol.status, Status::kSolved);

  // The case has the active set it claims.
  int active_bounds = 0, positive_slacks = 0;
  for (int i = 0; i <= c.horizon; ++i) {
    const auto k = static_cast<std::size_t>(i);
    positive_slacks += static_cast<int>((sol.s[k].array() > 1e-6).count());
    if (i < c.horizon) {
      active_bounds +=
          static_cast<int>((sol.lam_lb[k].array() > 1e-6).count() + (sol.lam_ub[k].array() > 1e-6).count());
    }
  }
  if (claims_active_bounds(c.kind) == 1) {
    EXPECT_GT(active_bounds, 0);
  } else if (claims_active_bounds(c.kind) == 0) {
    EXPECT_EQ(active_bounds, 0);
  }
  if (claims_positive_slacks(c.kind) == 1) {
    EXPECT_GT(positive_slacks, 0);
  } else {
    EXPECT_EQ(positive_slacks, 0);
  }
}

std::vector<Case> cases() {
  std::vector<Case> out;
  unsigned seed = 1000;
  for (int horizon : {1, 2, 5, 10, 20, 40, 60}) {
    for (Kind kind : {Kind::kFree, Kind::kBounds, Kind::kSoft, Kind::kStateSoft, Kind::kAll, Kind::kSingularQ}) {
      out.push_back(Case{horizon, kind, seed++});
    }
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Horizons, RandomQp, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return "N" + std::to_string(param_info.param.horizon) + "_" +
                                  kind_name(param_info.param.kind) + "_seed" + std::to_string(param_info.param.seed);
                         });

// A terminal row against the reachable set of x_N (with_terminal_row) that misses it by `gap`: the QP
// is infeasible, and the certificate (y, lam) runs through the dynamics and the input bounds.
struct RowCase {
  int horizon;
  double gap;
  unsigned seed;
};

// The embedding needs more iterations to certify infeasibility than to solve (tau -> 0 only
// linearly here): 24-40 for these.
constexpr int kInfeasibleIterations = 60;

class InfeasibleQp : public ::testing::TestWithParam<RowCase> {};

TEST_P(InfeasibleQp, IsReportedInfeasible) {
  const RowCase& c = GetParam();
  std::printf("[ seed     ] %u (N = %d, gap %g)\n", c.seed, c.horizon, c.gap);
  RandomQpOptions o;
  o.horizon = c.horizon;
  o.soft_rows = c.horizon <= 20 ? 17 : 3;
  o.bound = 0.3;
  const auto p = with_terminal_row(random_qp<kNx, kNu>(c.seed, o), c.seed + 7, c.gap);
  IpmSolver<kNx, kNu> solver(p.dimensions());
  solver.settings().max_iterations = kInfeasibleIterations;
  Solution<kNx, kNu> sol(p.dimensions());
  const Status status = solver.solve(p, &sol);
  std::printf("[ result   ] %s after %d iterations\n", to_string(status), sol.iterations);
  EXPECT_EQ(status, Status::kPrimalInfeasible) << to_string(status) << " after " << sol.iterations << " iterations";
}

std::vector<RowCase> row_cases() {
  std::vector<RowCase> out;
  unsigned seed = 2000;
  for (int horizon : {1, 2, 5, 10, 20, 40, 60}) {
    for (double gap : {1.0, 1e-2}) out.push_back(RowCase{horizon, gap, seed++});
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Horizons, InfeasibleQp, ::testing::ValuesIn(row_cases()),
                         [](const ::testing::TestParamInfo<RowCase>& param_info) {
                           return "N" + std::to_string(param_info.param.horizon) + "_gap_" +
                                  (param_info.param.gap >= 1.0 ? "1" : "0p01") + "_seed" +
                                  std::to_string(param_info.param.seed);
                         });

}  // namespace
}  // namespace fg::control::qp::testing
