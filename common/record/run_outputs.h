#pragma once
// The run outputs of docs/ARCHITECTURE.md ("Run outputs"): summary.json and trajectory.csv, built from
// a closed-loop result. Shared by `fgctl sim` (in-process) and, later, the distributed run.
#include "common/config/scenario.h"
#include "common/control/controller.h"
#include "common/control/governor/admissibility.h"
#include "common/control/simulation.h"
#include "idl/run_summary.pb.h"

#include <Eigen/Core>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fg::record {

// mean, p50, p99 (nearest rank) and max of samples, in the samples' unit.
Stats statistics(std::vector<double> samples);

void fill_world(const config::LoadedScenario& scenario, WorldSummary* world);

// Writes `summary` as JSON (proto field names) to path; throws std::runtime_error on I/O failure.
void write_summary_json(const RunSummary& summary, const std::string& path);

// The summary's key of a fallback reason: reasons that carry numbers (a DSM value, a deadline) are
// counted under their text with each number but a bare 0 written as "#":
// "candidate DSM -0.0123 < 0" -> "candidate DSM # < 0", "no NMPC solution within 15 ms" -> "... # ms".
std::string fallback_reason_key(const std::string& reason);

constexpr double kReachTolerance = 0.05;  // [m] a target counts as reached within this distance of r*

template <class Model>
RunSummary summarize(const config::LoadedScenario& scenario, const control::SimulationResult<Model>& result,
                     const Model& model, const geometry::ObstacleMap& truth, const std::string& controller, int horizon,
                     const std::string& mode) {
  const auto& plant = model.continuous();
  RunSummary s;
  s.set_scenario(scenario.name);
  s.set_scenario_path(scenario.path);
  s.set_controller(controller);
  s.set_horizon(horizon);
  s.set_mode(mode);
  s.mutable_vendor()->set_null_value(google::protobuf::NULL_VALUE);
  s.set_steps(static_cast<long>(result.steps.size()));
  s.set_ts_s(scenario.governor.sample_time);
  s.set_reach_tolerance_m(kReachTolerance);
  fill_world(scenario, s.mutable_world());

  const auto& tally = result.safety;
  auto* safety = s.mutable_safety();
  safety->set_min_clearance_m(tally.min_clearance);
  safety->set_max_abs_ydot(tally.state_abs_max.empty() ? 0.0 : tally.state_abs_max[0]);
  safety->set_t_min(tally.input_min(0));
  safety->set_t_max(tally.input_max(0));
  safety->set_tau_min(tally.input_min(1));
  safety->set_tau_max(tally.input_max(1));
  safety->set_violations(tally.violations);
  safety->set_input_violations(tally.input_violations);
  safety->set_velocity_violations(tally.state_violations);
  safety->set_clearance_violations(tally.clearance_violations);
  safety->set_samples_checked(tally.samples);

  // Targets: r* is the closest point of R_δ on the ground-truth map; where several are as close, the
  // one nearest to v when r was requested (v(k−1) of the step that first saw r), as the governor chooses.
  const control::StaticAdmissibility<Model> admissible(model, truth, scenario.governor);
  for (std::size_t i = 0; i < scenario.targets.size(); ++i) {
    const auto& target = scenario.targets[i];
    const typename Model::Reference r = target.r;
    typename Model::Reference v_before = plant.reference_of_state(scenario.initial_state);
    for (const auto& step : result.steps) {
      if (step.t + 1e-9 >= target.time) break;
      v_before = plant.reference_from_position(step.record.v);
    }
    const auto closest = admissible.closest_admissible_set(r, v_before);
    const typename Model::Reference r_star = closest.front();
    const double until = i + 1 < scenario.targets.size() ? scenario.targets[i + 1].time : 1e300;
    auto* t = s.add_targets();
    t->add_r(r(0));
    t->add_r(r(1));
    t->add_r_star(r_star(0));
    t->add_r_star(r_star(1));
    t->set_admissible((r_star - r).norm() < 1e-12);
    t->set_r_star_tie(closest.size() > 1);
    t->set_requested_at_s(target.time);
    t->mutable_reached_at_s()->set_null_value(google::protobuf::NULL_VALUE);
    double final_error = 0.0;
    for (const auto& step : result.steps) {
      if (step.t + 1e-9 < target.time || step.t + 1e-9 >= until) continue;
      const double error = (plant.reference_of_state(step.x) - r_star).norm();
      if (error <= kReachTolerance && t->reached_at_s().has_null_value())
        t->mutable_reached_at_s()->set_number_value(step.t);
      final_error = error;
    }
    t->set_final_error_m(final_error);
  }

  // (31): J = Σ ‖x_k − x̄_v(k)‖²_Q + ‖u_k − ū_v(k)‖²_R, and the same against the target r(k).
  double j_v = 0.0, j_r = 0.0;
  const auto& w = scenario.cost;
  auto stage_cost = [&](const typename Model::State& x, const typename Model::Input& u,
                        const typename Model::Reference& ref) {
    const typename Model::State dx = x - plant.equilibrium_state(ref);
    const typename Model::Input du = u - plant.equilibrium_input(ref);
    double c = 0.0;
    for (int i = 0; i < Model::kStates; ++i) c += w.state_weights[static_cast<std::size_t>(i)] * dx(i) * dx(i);
    for (int j = 0; j < Model::kInputs; ++j) c += w.input_weights[static_cast<std::size_t>(j)] * du(j) * du(j);
    return c;
  };
  std::vector<double> total, governor, nmpc, iterations;
  for (const auto& step : result.steps) {
    j_v += stage_cost(step.x, step.u, plant.reference_from_position(step.record.v));
    j_r += stage_cost(step.x, step.u, plant.reference_from_position(step.record.r));
    governor.push_back(1e3 * step.record.governor_seconds);
    nmpc.push_back(1e3 * step.record.controller_seconds);
    total.push_back(governor.back() + nmpc.back());
    (*s.mutable_decisions())[control::decision_name(step.record.decision)] += 1;
    if (step.record.source == control::CommandSource::kFallback) {
      (*s.mutable_fallback_reasons())[fallback_reason_key(step.record.reason)] += 1;
    }
    iterations.push_back(step.record.solver_iterations);
  }
  *s.mutable_solver_iterations() = statistics(iterations);
  s.mutable_cost()->set_j_cum_cl(j_v);
  s.mutable_cost()->set_j_cum_cl_target(j_r);
  *s.mutable_timing_ms()->mutable_total() = statistics(total);
  *s.mutable_timing_ms()->mutable_governor() = statistics(governor);
  *s.mutable_timing_ms()->mutable_nmpc() = statistics(nmpc);
  return s;
}

// trajectory.csv: k,t,y,z,phi,ydot,zdot,phidot,T,tau,v_y,v_z,r_y,r_z,source (+ extra columns).
template <class Model>
void write_trajectory_csv(const control::SimulationResult<Model>& result, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  // The contract columns of docs/ARCHITECTURE.md, then the governor's record. States and inputs are
  // written with 17 significant digits so that two runs can be compared to round-off.
  out << "k,t,y,z,phi,ydot,zdot,phidot,T,tau,v_y,v_z,r_y,r_z,source,decision,kappa,dsm,governor_ms,controller_ms,"
         "sqp_iterations,dsm_trajectory,dsm_terminal_energy,dsm_obstacles,dsm_ydot,dsm_T,dsm_tau,dsm_energy,"
         "dsm_energy_max\n";
  char line[1024];
  for (const auto& step : result.steps) {
    const auto& x = step.x;
    const auto& rec = step.record;
    const auto& dsm = rec.dsm;
    auto part = [](const std::vector<double>& parts, std::size_t i) { return i < parts.size() ? parts[i] : 0.0; };
    std::snprintf(line, sizeof line,
                  "%d,%.4f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.9g,%.9g,%s,%s,%.6g,%.9g,%.6g,"
                  "%.6g,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  step.k, step.t, x(0), x(1), x(2), x(3), x(4), x(5), step.u(0), step.u(1), rec.v(0), rec.v(1),
                  rec.r(0), rec.r(1), control::command_source_name(rec.source), control::decision_name(rec.decision),
                  rec.kappa, dsm.value, 1e3 * rec.governor_seconds, 1e3 * rec.controller_seconds, rec.solver_iterations,
                  dsm.trajectory, dsm.terminal_energy, dsm.obstacles, part(dsm.states, 0), part(dsm.inputs, 0),
                  part(dsm.inputs, 1), dsm.energy, dsm.energy_max);
    out << line;
  }
  out.flush();
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace fg::record
