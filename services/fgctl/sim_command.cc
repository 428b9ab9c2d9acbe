#include "services/fgctl/sim_command.h"

#include "services/common/controllers.h"
#include "services/fgctl/in_process_run.h"
#include "services/fgctl/summary_table.h"

#include "common/cli/args.h"
#include "common/config/scenario.h"
#include "common/record/run_outputs.h"

#include <google/protobuf/util/json_util.h>

#include <unistd.h>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iostream>

namespace fg::fgctl {
namespace {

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
                 "summary.json and trajectory.csv (docs/ARCHITECTURE.md, \"Run outputs\").\n"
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
  const bool nmpc = services::uses_nmpc(services::controller_option(controller_name, "fgctl sim"));

  config::LoadedScenario scenario;
  try {
    scenario = config::load_scenario_file(args.get("scenario"));
  } catch (const config::ScenarioError& e) {
    std::cerr << "fgctl sim: " << e.what() << '\n';
    return cli::kBadInput;
  }
  const int horizon = !nmpc ? 0 : args.has("horizon") ? args.get_int("horizon") : scenario.nmpc.horizon;
  if (nmpc && (horizon < 1 || horizon > config::kMaxHorizon))
    throw cli::UsageError("fgctl sim: --horizon must be in 1.." + std::to_string(config::kMaxHorizon));
  const std::string out_dir = args.has("out") ? args.get("out") : default_out_dir(scenario.name, controller_name);
  std::filesystem::create_directories(out_dir);

  std::function<void(int, int)> progress;
  if (!args.has("quiet"))
    progress = [tty = isatty(STDERR_FILENO) != 0, last = -1](int k, int steps) mutable {
      const int percent = steps > 0 ? 100 * k / steps : 100;
      if (tty) {  // one line, rewritten
        std::fprintf(stderr, "\rsim: step %d/%d (%3d%%)%s", k, steps, percent, k == steps ? "\n" : "");
      } else if (percent / 25 != last / 25 || k == steps) {  // a line per quarter in logs
        std::fprintf(stderr, "sim: step %d/%d (%d%%)\n", k, steps, percent);
      }
      last = percent;
    };
  const InProcessRun run = run_in_process(scenario, controller_name, horizon, progress);
  const record::RunSummary& summary = run.summary;
  record::write_summary_json(summary, out_dir + "/summary.json");
  record::write_trajectory_csv<services::Model>(run.result, out_dir + "/trajectory.csv");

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
