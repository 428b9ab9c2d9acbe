#include "services/fgctl/bench_command.h"

#include "common/cli/args.h"
#include "services/fgctl/bench_arrival.h"
#include "services/fgctl/bench_convergence.h"
#include "services/fgctl/bench_figures.h"
#include "services/fgctl/bench_services.h"
#include "services/fgctl/bench_table1.h"

#include <cstring>
#include <iostream>
#include <string>

namespace fg::fgctl {
namespace {
const char* kBenchUsage =
    "usage: fgctl bench <table1|fig4|fig5|arrival|convergence|services> [options]\n\n"
    "Reproduces the reference paper's results in one process, and measures the services over DDS:\n"
    "  table1    ERG+PSC and FG-NMPC for N = 5, 10, 15, 40, 60: Table I beside the paper's, speed goals\n"
    "  fig4      states and inputs of FG-NMPC for each N (Fig. 4)\n"
    "  fig5      the terminal LQR's input penalty rescaled, with and without obstacles (Fig. 5)\n"
    "  arrival   arrival on seeded families of worlds, every controller and navigation field mode\n"
    "  convergence  every NMPC solve in closed loop per horizon and SQP Hessian: converged share, iterations\n"
    "  services  the four services over DDS beside the in-process loop: added cycle time, peak RSS\n\n"
    "`fgctl bench <name> --help` describes each; `--results docs/RESULTS.md` regenerates its section of the page.\n";
}  // namespace

int bench_command(int argc, char** argv, int first) {
  if (first >= argc || !std::strcmp(argv[first], "--help") || !std::strcmp(argv[first], "-h")) {
    std::cout << kBenchUsage;
    return first >= argc ? cli::kUsage : cli::kOk;
  }
  const std::string name = argv[first];
  if (name == "table1") return bench_table1(argc, argv, first + 1);
  if (name == "fig4") return bench_fig4(argc, argv, first + 1);
  if (name == "fig5") return bench_fig5(argc, argv, first + 1);
  if (name == "services") return bench_services(argc, argv, first + 1);
  if (name == "arrival") return bench_arrival(argc, argv, first + 1);
  if (name == "convergence") return bench_convergence(argc, argv, first + 1);
  throw cli::UsageError("fgctl bench: unknown benchmark '" + name +
                        "' (known: table1, fig4, fig5, arrival, convergence, services)");
}

}  // namespace fg::fgctl
