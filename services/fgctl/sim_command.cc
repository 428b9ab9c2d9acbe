#include "services/fgctl/sim_command.h"

#include "services/fgctl/summary_table.h"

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
