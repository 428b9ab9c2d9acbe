// Random stage-structured QPs (NX = 6, NU = 2, the NMPC's size): the structured solver meets the
// KKT conditions to 1e-8 and agrees with the dense reference to 1e-6.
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

bool expects_active_bounds(Kind kind) { return kind == Kind::kBounds || kind == Kind::kAll || kind == Kind::kSingularQ; }
bool expects_active_soft(Kind kind) { return kind != Kind::kFree && kind != Kind::kBounds; }

class RandomQp : public ::testing::TestWithParam<Case> {};

TEST_P(RandomQp, MeetsKktAndMatchesDenseReference) {
  const Case& c = GetParam();
  std::printf("[ seed     ] %u (N = %d, %s)\n", c.seed, c.horizon, kind_name(c.kind).c_str());
  SCOPED_TRACE("seed " + std::to_string(c.seed));
  const auto p = random_qp<kNx, kNu>(c.seed, options(c));
  IpmSolver<kNx, kNu> solver(p.dimensions());
  Solution<kNx, kNu> sol(p.dimensions());
  const Status status = solver.solve(p, &sol);
  ASSERT_EQ(status, Status::kSolved) << to_string(status) << " after " << sol.iterations << " iterations";
  EXPECT_LE(sol.iterations, 25);
  EXPECT_LE(sol.residuals.stationarity, 1e-9);
  EXPECT_LE(sol.residuals.complementarity, 1e-9);

  const KktError e = kkt_error(p, sol);
  EXPECT_LE(e.stationarity, 1e-8);
  EXPECT_LE(e.primal, 1e-8);
  EXPECT_LE(e.dual_sign, 0.0);
  EXPECT_LE(e.complementarity, 1e-8);

  DenseLayout layout;
  const DenseQp dense = to_dense(p, &layout);
  const DenseResult ref = solve_dense(dense);
  ASSERT_TRUE(ref.converged);
  const double scale = 1.0 + ref.z.lpNorm<Eigen::Infinity>();
  double diff = 0.0;
  for (int i = 0; i <= c.horizon; ++i) {
    const auto k = static_cast<std::size_t>(i);
    diff = std::max(diff, (sol.x[k] - ref.z.segment<kNx>(layout.x[k])).lpNorm<Eigen::Infinity>());
    if (sol.s[k].size() > 0) {
      diff = std::max(diff, (sol.s[k] - ref.z.segment(layout.s[k], sol.s[k].size())).lpNorm<Eigen::Infinity>());
    }
    if (i < c.horizon) diff = std::max(diff, (sol.u[k] - ref.z.segment<kNu>(layout.u[k])).lpNorm<Eigen::Infinity>());
  }
  EXPECT_LE(diff / scale, 1e-6);
  EXPECT_NEAR(cost(p, sol), ref.objective, 1e-8 * (1.0 + std::abs(ref.objective)));
  EXPECT_NEAR(sol.objective, ref.objective, 1e-8 * (1.0 + std::abs(ref.objective)));

  // The case has the active set it claims.
  int active_bounds = 0, positive_slacks = 0;
  for (int i = 0; i <= c.horizon; ++i) {
    const auto k = static_cast<std::size_t>(i);
    positive_slacks += static_cast<int>((sol.s[k].array() > 1e-6).count());
    if (i < c.horizon) {
      active_bounds += static_cast<int>((sol.lam_lb[k].array() > 1e-6).count() + (sol.lam_ub[k].array() > 1e-6).count());
    }
  }
  if (expects_active_bounds(c.kind)) {
    EXPECT_GT(active_bounds, 0);
  } else {
    EXPECT_EQ(active_bounds, 0);
  }
  if (expects_active_soft(c.kind)) {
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
                           return "N" + std::to_string(param_info.param.horizon) + "_" + kind_name(param_info.param.kind) + "_seed" +
                                  std::to_string(param_info.param.seed);
                         });

}  // namespace
}  // namespace fg::control::qp::testing
