#include "services/fgctl/sim_command.h"

#include "common/cli/args.h"
#include "common/config/scenario.h"
#include "common/control/erg_psc.h"
#include "common/control/fg_nmpc.h"
#include "common/control/simulation.h"
#include "common/control/terminal_law.h"
#include "common/model/planar_quadrotor.h"
#include "common/record/run_outputs.h"

#include <google/protobuf/util/json_util.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <unistd.h>

namespace fg::fgctl {
namespace {

using Model = model::DiscreteModel<model::PlanarQuadrotor>;

std::string default_out_dir(const std::string& scenario, const std::string& controller) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "out/sim-" + scenario + "-" + controller + "-" + stamp;
}

void print_summary(const record::RunSummary& s, const std::string& out_dir) {
  const auto& safety = s.safety();
  std::printf("scenario %s, controller %s, %ld steps of %.3f s, in one process\n", s.scenario().c_str(),
              s.controller().c_str(), static_cast<long>(s.steps()), s.ts_s());
  std::printf("safety: %ld violations in %ld samples; min clearance %.4f m; max |ydot| %.4f m/s; "
              "T in [%.3f, %.3f] N; tau in [%.3f, %.3f] N m\n",
              static_cast<long>(safety.violations()), static_cast<long>(safety.samples_checked()),
              safety.min_clearance_m(), safety.max_abs_ydot(), safety.t_min(), safety.t_max(), safety.tau_min(),
              safety.tau_max());
  std::printf("%-16s %-18s %-10s %-10s %-14s\n", "target r", "r*", "requested", "reached", "final error");
  for (const auto& t : s.targets()) {
    char r[40], rs[40], reached[24];
    std::snprintf(r, sizeof r, "[%.2f, %.2f]", t.r(0), t.r(1));
    std::snprintf(rs, sizeof rs, "[%.3f, %.3f]%s", t.r_star(0), t.r_star(1), t.admissible() ? "" : "*");
    if (t.reached_at_s().has_null_value()) std::snprintf(reached, sizeof reached, "never");
    else std::snprintf(reached, sizeof reached, "%.2f s", t.reached_at_s().number_value());
    std::printf("%-16s %-18s %-10.2f %-10s %.4f m\n", r, rs, t.requested_at_s(), reached, t.final_error_m());
  }
  std::printf("(* inadmissible target: r* is the closest point of R_delta)\n");
  std::printf("cost J_cum_cl (31) %.1f; against the target %.1f\n", s.cost().j_cum_cl(), s.cost().j_cum_cl_target());
  const auto& g = s.timing_ms().governor();
  const auto& c = s.timing_ms().nmpc();
  std::printf("time per step [ms]: governor mean %.4f p50 %.4f p99 %.4f max %.4f; controller mean %.4f max %.4f\n",
              g.mean(), g.p50(), g.p99(), g.max(), c.mean(), c.max());
  std::printf("decisions:");
  for (const auto& [name, count] : s.decisions()) std::printf(" %s %ld", name.c_str(), static_cast<long>(count));
  std::printf("\noutputs: %s/summary.json, %s/trajectory.csv\n", out_dir.c_str(), out_dir.c_str());
}

}  // namespace

int sim_command(int argc, char** argv, int first) {
  cli::Args args("fgctl sim",
                 "Runs the closed loop in one process (plant integrated with substeps) and writes\n"
                 "summary.json and trajectory.csv (ARCHITECTURE.md, \"Run outputs\").\n"
                 "Controllers: fg-nmpc (Algorithm 1), nmpc (the NMPC alone, v = r), erg-psc (ERG + PSC,\n"
                 "the first column of Table I).",
                 {{"scenario", "FILE", "scenario file (protobuf text format)", ""},
                  {"controller", "NAME", "fg-nmpc | nmpc | erg-psc", "fg-nmpc"},
                  {"horizon", "N", "NMPC horizon N (NMPC controllers; default: the scenario's)", ""},
                  {"out", "DIR", "output folder", "out/sim-<scenario>-<controller>-<time>"},
                  {"json", "", "print summary.json to stdout instead of the table", ""},
                  {"quiet", "", "no progress on stderr", ""}});
  if (!args.parse(argc, argv, first)) return cli::kOk;
  if (!args.has("scenario")) throw cli::UsageError("fgctl sim: --scenario FILE is required (see --help)");
  const std::string controller_name = args.get("controller");
  if (controller_name != "erg-psc" && controller_name != "fg-nmpc" && controller_name != "nmpc")
    throw cli::UsageError("fgctl sim: unknown controller '" + controller_name + "' (known: fg-nmpc, nmpc, erg-psc)");

  config::LoadedScenario scenario;
  try {
    scenario = config::load_scenario_file(args.get("scenario"));
  } catch (const config::ScenarioError& e) {
    std::cerr << "fgctl sim: " << e.what() << '\n';
    return cli::kBadInput;
  }
  const bool uses_nmpc = controller_name != "erg-psc";
  const int horizon = !uses_nmpc ? 0 : args.has("horizon") ? args.get_int("horizon") : scenario.nmpc.horizon;
  if (uses_nmpc && horizon < 1) throw cli::UsageError("fgctl sim: --horizon must be >= 1");
  const std::string out_dir = args.has("out") ? args.get("out") : default_out_dir(scenario.name, controller_name);
  std::filesystem::create_directories(out_dir);

  const model::PlanarQuadrotor plant(scenario.vehicle);
  const Model model(plant, scenario.governor.sample_time, scenario.model_substeps);
  const geometry::ObstacleMap truth = scenario.make_map();
  const control::TerminalLaw<Model> law(model, scenario.cost, plant.reference_of_state(scenario.initial_state));
  control::nmpc::OcpSettings ocp_settings;
  ocp_settings.horizon = std::max(horizon, 1);
  ocp_settings.obstacle_margin = scenario.governor.obstacle_margin;
  ocp_settings.state_bound_margin = scenario.governor.state_bound_margin;
  const control::nmpc::Ocp<Model> ocp(law, scenario.cost, ocp_settings);
  control::nmpc::SqpSettings sqp_settings;
  sqp_settings.max_iterations = scenario.nmpc.sqp_max_iterations;
  sqp_settings.max_qp_iterations = scenario.nmpc.qp_max_iterations;
  control::nmpc::InProcessNmpcClient<Model> client(ocp, sqp_settings, truth);
  std::unique_ptr<control::Controller<Model>> controller;
  if (controller_name == "erg-psc") controller = std::make_unique<control::ErgPsc<Model>>(law, truth, scenario.governor);
  else if (controller_name == "fg-nmpc")
    controller = std::make_unique<control::FgNmpc<Model>>(law, truth, scenario.governor, client, horizon);
  else controller = std::make_unique<control::UngovernedNmpc<Model>>(law, client, horizon);

  std::vector<control::TimedTarget> targets;
  for (const auto& t : scenario.targets) targets.push_back({t.time, plant.reference_position(t.r)});
  control::SimulationOptions options;
  options.sample_time = scenario.governor.sample_time;
  options.duration = scenario.duration;
  options.plant_substeps = scenario.plant_substeps;
  const bool quiet = args.has("quiet");
  if (!quiet)
    options.progress = [tty = isatty(STDERR_FILENO) != 0, last = -1](int k, int steps) mutable {
      const int percent = steps > 0 ? 100 * k / steps : 100;
      if (tty) {  // one line, rewritten
        std::fprintf(stderr, "\rsim: step %d/%d (%3d%%)%s", k, steps, percent, k == steps ? "\n" : "");
      } else if (percent / 25 != last / 25 || k == steps) {  // a line per quarter in logs
        std::fprintf(stderr, "sim: step %d/%d (%d%%)\n", k, steps, percent);
      }
      last = percent;
    };
  const auto result = control::simulate<Model>(plant, *controller, truth, scenario.initial_state, targets, options);
  const record::RunSummary summary =
      record::summarize<Model>(scenario, result, model, truth, controller_name, horizon, "in-process");
  record::write_summary_json(summary, out_dir + "/summary.json");
  record::write_trajectory_csv<Model>(result, out_dir + "/trajectory.csv");

  if (args.has("json")) {
    std::string json;
    google::protobuf::util::JsonPrintOptions print;
    print.preserve_proto_field_names = true;
    print.always_print_primitive_fields = true;
    (void)google::protobuf::util::MessageToJsonString(summary, &json, print);
    std::cout << json << '\n';
  } else {
    print_summary(summary, out_dir);
  }
  return summary.safety().violations() == 0 ? cli::kOk : cli::kSafetyViolated;
}

}  // namespace fg::fgctl
