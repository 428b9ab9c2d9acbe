#include "services/fgctl/bench_convergence.h"

#include "common/cli/args.h"
#include "common/config/scenario.h"
#include "common/control/nmpc/recorded_request.h"
#include "services/fgctl/arrival_worlds.h"
#include "services/fgctl/bench_support.h"
#include "services/fgctl/in_process_run.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fg::fgctl {
namespace {

// Every NMPC solve of one group of runs (one Hessian, one horizon, one family of worlds).
struct Solves {
  int count = 0;
  int converged = 0;
  std::vector<double> iterations, milliseconds, kkt;
  int fallback_solver_failed = 0;  // steps of Algorithm 1 sent to the fallback by an unsolved OCP
  void add(const control::nmpc::NmpcReply<services::Model>& reply) {
    ++count;
    converged += reply.solved;
    iterations.push_back(reply.sqp_iterations);
    milliseconds.push_back(reply.solve_seconds * 1e3);
    kkt.push_back(reply.kkt_residual);
  }
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// The SQP `against` names: Appendix A's Gauss-Newton one, or the exact Hessian's without the
// refinements that make it finish (second-order correction, damping, the QP's cold restart).
void set_baseline(const std::string& against, config::LoadedScenario* scenario, control::nmpc::SqpSettings* settings) {
  scenario->nmpc.exact_hessian = against != "gauss-newton";
  settings->exact_hessian = scenario->nmpc.exact_hessian;
  settings->max_total_qp_iterations = std::numeric_limits<int>::max();  // the paper's limits only
  if (against == "exact-unrefined") {
    settings->second_order_correction = false;
    settings->damping = 0.0;
    settings->qp_cold_restart = false;
  }
}

// The Fig. 3 requests the SQP `against` did not finish within its limit (`count` per horizon), each
// with the optimum of a long solve (the exact Hessian, 500 iterations, KKT 1e-9, where the
// merit's rounding does not yet stop the line search, as it can below 1e-10): test data.
int record_hard_requests(config::LoadedScenario scenario, const std::string& against, const std::vector<int>& horizons,
                         int count, const std::string& path) {
  using Model = services::Model;
  std::ofstream out(path);
  if (!out) {
    std::cerr << "fgctl bench convergence: cannot write " << path << '\n';
    return cli::kBadInput;
  }
  out << "# NMPC requests of FG-NMPC on " << scenario.path << " that the " << against << " SQP did not finish in "
      << scenario.nmpc.sqp_max_iterations << " iterations, with the optimum of a long solve\n"
      << "# (fgctl bench convergence --record-hard --record-against " << against
      << "; format: common/control/nmpc/recorded_request.h)\n";
  const geometry::ObstacleMap map = scenario.make_map();
  int written = 0;
  for (const int n : horizons) {
    std::vector<control::nmpc::NmpcRequest<Model>> hard;
    const services::ControlStack baseline_stack(scenario, n);
    control::nmpc::SqpSettings baseline = baseline_stack.sqp;
    set_baseline(against, &scenario, &baseline);
    control::nmpc::SqpSolver<Model> baseline_solver(baseline_stack.ocp, baseline);
    run_in_process(scenario, "fg-nmpc", n, {}, [&](const auto& request, const auto& reply) {
      // The run's own solver is the scenario's; the baseline's settings beyond exact_hessian are
      // not the scenario's, so each request is solved again by the baseline itself.
      if (static_cast<int>(hard.size()) >= count) return;
      const auto r = against == "gauss-newton"
                         ? control::nmpc::SqpStatus(reply.status)
                         : baseline_solver.solve(request.x, request.v, request.warm_start, map).status;
      if (r == control::nmpc::SqpStatus::kIterationLimit || r == control::nmpc::SqpStatus::kQpFailure)
        hard.push_back(request);
    });
    scenario.nmpc.exact_hessian = true;
    const services::ControlStack stack(scenario, n);
    control::nmpc::SqpSettings settings = stack.sqp;
    settings.max_iterations = 500;
    settings.max_total_qp_iterations = std::numeric_limits<int>::max();
    settings.kkt_tolerance = 1e-9;
    control::nmpc::SqpSolver<Model> solver(stack.ocp, settings);
    control::nmpc::SqpSolver<Model> built(stack.ocp, stack.sqp);
    for (const auto& request : hard) {
      const auto r = solver.solve(request.x, request.v, request.warm_start, map);
      if (r.status != control::nmpc::SqpStatus::kConverged) {
        std::cerr << "fgctl bench convergence: N = " << n << ", request " << request.seq << ": the long solve ended "
                  << control::nmpc::to_string(r.status) << " after " << r.iterations
                  << " iterations at a KKT residual of " << r.kkt_residual << "; left out\n";
        continue;
      }
      // Test data asserts that the SQP as built finishes each request: one it does not finish either
      // is said and left out (the benchmark's table counts it among the unconverged).
      const auto ours = built.solve(request.x, request.v, request.warm_start, map);
      if (ours.status != control::nmpc::SqpStatus::kConverged) {
        std::cerr << "fgctl bench convergence: N = " << n << ", request " << request.seq << ": the SQP as built ends "
                  << control::nmpc::to_string(ours.status) << " too; left out\n";
        continue;
      }
      control::nmpc::RecordedRequest<Model> recorded;
      recorded.horizon = n;
      recorded.seq = request.seq;
      recorded.x = request.x;
      recorded.v = request.v;
      recorded.warm_start = request.warm_start;
      recorded.objective = r.objective;
      recorded.first_input = r.trajectory.inputs.front();
      control::nmpc::write_recorded_request(out, recorded);
      ++written;
    }
  }
  std::fprintf(stderr, "convergence: %d hard requests written to %s\n", written, path.c_str());
  return out ? cli::kOk : cli::kFailure;
}

}  // namespace

int bench_convergence(int argc, char** argv, int first) {
  cli::Args args("fgctl bench convergence",
                 "The SQP's convergence in closed loop: FG-NMPC flies Fig. 3 and seeded arrival worlds in\n"
                 "process for each horizon N and each Hessian of the SQP's QPs (exact: the Lagrangian's\n"
                 "with the dynamics' curvature, beyond Appendix A; gauss-newton: the paper's), and every\n"
                 "NMPC solve is counted: the share converged within the iteration limit (15), SQP iterations\n"
                 "mean/p50/p99, solve time p50/p99, the KKT residual reached (p50/max), and the steps of\n"
                 "Algorithm 1 that fell back because the OCP was not solved (fallback_solver_failed).",
                 {{"horizons", "LIST", "NMPC horizons N", "5,10,15,20,40,60"},
                  {"hessians", "LIST", "exact and/or gauss-newton", "exact,gauss-newton"},
                  {"worlds", "N", "arrival worlds per kind (circles, boxes, polygons, walls), seeds --seed..", "2"},
                  {"seed", "S", "first seed of the arrival worlds", "1"},
                  {"scenario", "FILE", "the Fig. 3 scenario", "deploy/scenarios/paper_fig3.textproto"},
                  {"json", "", "one JSON object per group on stdout instead of the table", ""},
                  {"results", "FILE", "replace the convergence section of this page (docs/RESULTS.md)", ""},
                  {"record-hard", "FILE",
                   "instead: write the Fig. 3 requests the --record-against SQP did not finish, with the optimum of a "
                   "long solve (test data)",
                   ""},
                  {"record-horizons", "LIST", "--record-hard: the horizons", "20,40,60"},
                  {"record-count", "K", "--record-hard: requests per horizon", "3"},
                  {"record-against", "SQP",
                   "--record-hard: the SQP whose failures are recorded: gauss-newton (Appendix A's) or exact-unrefined "
                   "(the exact Hessian without correction, damping and cold restart)",
                   "gauss-newton"},
                  {"quiet", "", "no progress on stderr", ""}});
  if (!args.parse(argc, argv, first)) return cli::kOk;
  const std::vector<int> horizons = bench::parse_horizons(args.get("horizons"), "horizons");
  std::vector<bool> exact;
  for (const auto& h : bench::split_list(args.get("hessians"))) {
    if (h != "exact" && h != "gauss-newton")
      throw cli::UsageError("fgctl bench convergence: --hessians: '" + h + "' (known: exact, gauss-newton)");
    exact.push_back(h == "exact");
  }
  const int count = args.get_int("worlds");
  if (count < 0 || count > 100) throw cli::UsageError("fgctl bench convergence: --worlds must be in [0, 100]");
  const int seed = args.get_int("seed");
  if (seed < 0) throw cli::UsageError("fgctl bench convergence: --seed must be >= 0");

  std::vector<std::pair<std::string, config::LoadedScenario>> worlds;  // (family, scenario)
  try {
    worlds.emplace_back("fig3", config::load_scenario_file(args.get("scenario")));
  } catch (const config::ScenarioError& e) {
    std::cerr << "fgctl bench convergence: " << e.what() << '\n';
    return cli::kBadInput;
  }
  if (args.has("record-hard")) {
    const int per_horizon = args.get_int("record-count");
    if (per_horizon < 1 || per_horizon > 100)
      throw cli::UsageError("fgctl bench convergence: --record-count must be in [1, 100]");
    const std::string against = args.get("record-against");
    if (against != "gauss-newton" && against != "exact-unrefined")
      throw cli::UsageError("fgctl bench convergence: --record-against: '" + against +
                            "' (known: gauss-newton, exact-unrefined)");
    return record_hard_requests(worlds.front().second, against,
                                bench::parse_horizons(args.get("record-horizons"), "record-horizons"), per_horizon,
                                args.get("record-hard"));
  }
  for (WorldKind kind : {WorldKind::kCircles, WorldKind::kBoxes, WorldKind::kPolygons, WorldKind::kWalls})
    for (int i = 0; i < count; ++i) {
      const ArrivalWorld w = generate_arrival_world(kind, static_cast<std::uint64_t>(seed + i), 0.0);
      worlds.emplace_back("arrival", config::parse_scenario(w.text, w.name));
    }

  const int runs = static_cast<int>(worlds.size() * horizons.size() * exact.size());
  bench::Progress progress("convergence", runs, !args.has("quiet"));
  std::map<std::tuple<bool, int, std::string>, Solves> groups;  // (exact, N, family)
  int index = 0;
  for (const bool e : exact)
    for (const int n : horizons)
      for (auto& [family, scenario] : worlds) {
        scenario.nmpc.exact_hessian = e;
        Solves& s = groups[{e, n, family}];
        const InProcessRun run = run_in_process(scenario, "fg-nmpc", n, progress.run(index++, scenario.name),
                                                [&](const auto&, const auto& reply) { s.add(reply); });
        const auto& decisions = run.summary.decisions();
        if (const auto it = decisions.find("fallback_solver_failed"); it != decisions.end())
          s.fallback_solver_failed += static_cast<int>(it->second);
      }
  progress.done();
  if (!args.has("json"))
    std::printf("%-13s %3s %-8s %7s %10s %6s %4s %4s %9s %9s %9s %9s %9s\n", "hessian", "N", "worlds", "solves",
                "converged", "mean", "p50", "p99", "ms p50", "ms p99", "kkt p50", "kkt max", "fallback");
  for (const auto& [key, s] : groups) {
    const auto& [e, n, family] = key;
    const double share = s.count ? 100.0 * s.converged / s.count : 0.0;
    if (args.has("json")) {
      std::printf(
          "{\"hessian\": \"%s\", \"horizon\": %d, \"worlds\": \"%s\", \"solves\": %d, \"converged\": %d, "
          "\"iterations_mean\": %.3f, \"iterations_p50\": %.0f, \"iterations_p99\": %.0f, \"ms_p50\": %.4f, "
          "\"ms_p99\": %.4f, \"kkt_p50\": %.3e, \"kkt_max\": %.3e, \"fallback_solver_failed\": %d}\n",
          e ? "exact" : "gauss-newton", n, family.c_str(), s.count, s.converged, mean(s.iterations),
          quantile(s.iterations, 0.5), quantile(s.iterations, 0.99), quantile(s.milliseconds, 0.5),
          quantile(s.milliseconds, 0.99), quantile(s.kkt, 0.5), quantile(s.kkt, 1.0), s.fallback_solver_failed);
      continue;
    }
    char converged[32];
    std::snprintf(converged, sizeof converged, "%.2f %%", share);
    std::printf("%-13s %3d %-8s %7d %10s %6.2f %4.0f %4.0f %9.3f %9.3f %9.1e %9.1e %9d\n", e ? "exact" : "gauss-newton",
                n, family.c_str(), s.count, converged, mean(s.iterations), quantile(s.iterations, 0.5),
                quantile(s.iterations, 0.99), quantile(s.milliseconds, 0.5), quantile(s.milliseconds, 0.99),
                quantile(s.kkt, 0.5), quantile(s.kkt, 1.0), s.fallback_solver_failed);
  }
  std::fflush(stdout);
  if (args.has("results")) {
    std::ostringstream page;
    page
        << "## Convergence of the SQP in closed loop\n\n"
        << "- command: `" << bench::command_line(argc, argv) << "` (generated " << bench::now_text() << ")\n"
        << "- machine: " << bench::describe(bench::this_machine()) << "; shared with other work, so times are noisy\n"
        << "- every NMPC solve of FG-NMPC flying Fig. 3 (`" << args.get("scenario") << "`) and " << 4 * count
        << " seeded arrival worlds (circles, boxes, polygons, walls; seeds " << seed << "..) in process; converged:"
        << " within the SQP's 15 iterations (relative KKT residual 1e-5, dynamics 1e-8); fallback: steps of Algorithm 1"
        << " sent to the fallback by an unsolved OCP (`fallback_solver_failed`)\n"
        << "- exact: the QPs' Hessian holds the dynamics' curvature weighted by the last costates (beyond Appendix A),"
        << " its PSD projection when that QP fails or its step does not descend, Gauss-Newton before the first "
           "costates,"
        << " damped (Levenberg-Marquardt) after a step it could not take whole; gauss-newton: Appendix A's. Both with"
        << " a second-order correction of a rejected full step and the QP's cold restart (docs/QP-NOTES.md)\n\n"
        << "| Hessian | N | worlds | solves | converged | iterations mean / p50 / p99 | solve ms p50 / p99 | KKT p50 / "
           "max | fallback |\n"
        << "|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& [key, s] : groups) {
      const auto& [e, n, family] = key;
      char row[320];
      std::snprintf(
          row, sizeof row, "| %s | %d | %s | %d | %.2f %% | %.2f / %.0f / %.0f | %.3f / %.3f | %.1e / %.1e | %d |\n",
          e ? "exact" : "gauss-newton", n, family.c_str(), s.count, s.count ? 100.0 * s.converged / s.count : 0.0,
          mean(s.iterations), quantile(s.iterations, 0.5), quantile(s.iterations, 0.99), quantile(s.milliseconds, 0.5),
          quantile(s.milliseconds, 0.99), quantile(s.kkt, 0.5), quantile(s.kkt, 1.0), s.fallback_solver_failed);
      page << row;
    }
    bench::update_results_page(args.get("results"), "convergence", page.str());
  }
  return cli::kOk;
}

}  // namespace fg::fgctl
