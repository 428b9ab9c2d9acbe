// Solve time of the structured QP solver at the NMPC's size (NX = 6, NU = 2, 17 soft rows per stage
// on the state, box input bounds): cold start, warm start from the solution of a perturbed problem
// (what the SQP sees from one iteration to the next), and time per iteration.
#include "common/control/qp/ipm_solver.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using fg::control::qp::Dimensions;
using fg::control::qp::IpmSolver;
using fg::control::qp::Problem;
using fg::control::qp::Solution;
using fg::control::qp::Status;

constexpr int kNx = 6;
constexpr int kNu = 2;
constexpr int kSoftRows = 17;

// A planar-quadrotor-like double integrator (position, velocity, attitude-ish states), quadratic
// costs, |u| <= 1 and 17 soft state rows (2 velocity limits, 15 obstacle half-planes).
Problem<kNx, kNu> nmpc_like_qp(int horizon, unsigned seed, double perturbation) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Problem<kNx, kNu> p(Dimensions::uniform(horizon, kSoftRows));
  const double dt = 0.05;
  p.x0 << 1.0, -0.5, 0.3, 0.0, 0.1, 0.0;
  p.x0 += perturbation * Eigen::Matrix<double, kNx, 1>::NullaryExpr([&] { return normal(gen); });
  for (auto& st : p.stages) {
    st.A.setIdentity();
    st.A(0, 2) = dt;
    st.A(1, 3) = dt;
    st.A(2, 4) = 9.81 * dt;
    st.A(3, 5) = dt;
    st.B(4, 0) = dt;
    st.B(5, 1) = dt;
    st.Q.diagonal() << 10.0, 10.0, 1.0, 1.0, 0.1, 0.1;
    st.R.diagonal() << 0.5, 0.5;
    st.q = -st.Q * Eigen::Matrix<double, kNx, 1>::Constant(0.2);
    st.lb.setConstant(-1.0);
    st.ub.setConstant(1.0);
    st.E.row(0) << 0, 0, 1, 0, 0, 0;
    st.E.row(1) << 0, 0, 0, 1, 0, 0;
    st.c.head<2>().setConstant(-0.8);
    for (int j = 2; j < kSoftRows; ++j) {
      const double angle = 2.0 * M_PI * j / kSoftRows;
      st.E(j, 0) = -std::cos(angle);
      st.E(j, 1) = -std::sin(angle);
      st.c(j) = 0.3 + 0.1 * normal(gen);  // obstacles around the path: some rows violated
    }
    st.rs.setConstant(1e3);
  }
  p.terminal.Q = 10.0 * p.stages.front().Q;
  p.terminal.E = p.stages.front().E;
  p.terminal.c = p.stages.front().c;
  p.terminal.rs.setConstant(1e3);
  return p;
}

void BM_ColdSolve(benchmark::State& state) {
  const int horizon = static_cast<int>(state.range(0));
  const auto qp = nmpc_like_qp(horizon, 1, 0.0);
  IpmSolver<kNx, kNu> solver(qp.dimensions());
  Solution<kNx, kNu> sol(qp.dimensions());
  int iterations = 0;
  for (auto _ : state) {
    const Status status = solver.solve(qp, &sol);
    benchmark::DoNotOptimize(status);
    iterations = sol.iterations;
  }
  if (sol.status != Status::kSolved) state.SkipWithError("not solved");
  state.counters["iterations"] = iterations;
  state.counters["per_iteration_us"] = benchmark::Counter(static_cast<double>(iterations) * 1e-6 * state.iterations(),
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_WarmSolve(benchmark::State& state) {
  const int horizon = static_cast<int>(state.range(0));
  // The guess is the solution of a nearby QP (x0 and obstacles perturbed).
  const auto previous = nmpc_like_qp(horizon, 1, 0.0);
  const auto qp = nmpc_like_qp(horizon, 1, 0.02);
  IpmSolver<kNx, kNu> solver(qp.dimensions());
  Solution<kNx, kNu> guess(qp.dimensions());
  solver.solve(previous, &guess);
  Solution<kNx, kNu> sol(qp.dimensions());
  int iterations = 0;
  for (auto _ : state) {
    const Status status = solver.solve(qp, guess.x, guess.u, &sol);
    benchmark::DoNotOptimize(status);
    iterations = sol.iterations;
  }
  if (sol.status != Status::kSolved) state.SkipWithError("not solved");
  state.counters["iterations"] = iterations;
  state.counters["per_iteration_us"] = benchmark::Counter(static_cast<double>(iterations) * 1e-6 * state.iterations(),
                                                          benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_FixedIterations(benchmark::State& state) {
  // Exactly 10 iterations (the iteration limit stops it): the time per iteration against N.
  const int horizon = static_cast<int>(state.range(0));
  const auto qp = nmpc_like_qp(horizon, 1, 0.0);
  IpmSolver<kNx, kNu> solver(qp.dimensions());
  solver.settings().max_iterations = 10;
  solver.settings().tolerance = 1e-300;
  Solution<kNx, kNu> sol(qp.dimensions());
  for (auto _ : state) {
    const Status status = solver.solve(qp, &sol);
    benchmark::DoNotOptimize(status);
  }
  state.counters["iterations"] = sol.iterations;
  state.counters["per_iteration_us"] =
      benchmark::Counter(static_cast<double>(sol.iterations) * 1e-6 * state.iterations(),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["per_iteration_per_stage_ns"] =
      benchmark::Counter(static_cast<double>(sol.iterations) * horizon * 1e-9 * state.iterations(),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_ColdSolve)->Arg(5)->Arg(10)->Arg(15)->Arg(20)->Arg(40)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WarmSolve)->Arg(5)->Arg(10)->Arg(15)->Arg(20)->Arg(40)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FixedIterations)->Arg(5)->Arg(10)->Arg(15)->Arg(20)->Arg(40)->Arg(60)->Unit(benchmark::kMicrosecond);
