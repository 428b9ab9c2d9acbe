#pragma once
// What the `fgctl bench` commands share: the machine they ran on, a progress bar over several runs,
// peak-RSS measurement, list parsing, the figure script, and the sections of docs/RESULTS.md.
#include "common/config/scenario.h"
#include "common/control/simulation.h"
#include "idl/run_summary.pb.h"
#include "services/common/control_stack.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace fg::fgctl::bench {

// CPU model (/proc/cpuinfo), cores, kernel (uname), compiler and build of this binary.
struct Machine {
  std::string cpu;
  unsigned cores = 0;
  std::string kernel;
  std::string compiler;
  std::string build;  // "optimised (NDEBUG)" or "debug (assertions on)"
};
Machine this_machine();
std::string describe(const Machine& m);  // one line

// A progress bar on stderr over `runs` runs (one line rewritten on a terminal, a line per run in a log).
class Progress {
 public:
  Progress(std::string label, int runs, bool enabled);
  // The control::SimulationOptions::progress of run `index` (0-based), named `name`.
  std::function<void(int k, int steps)> run(int index, const std::string& name);
  void done();

 private:
  void draw(double fraction, const std::string& detail);
  std::string label_;
  int runs_;
  bool enabled_, tty_;
  int index_ = 0;
  std::string name_;
};

// Peak resident set size: reset_peak_rss() clears the kernel's high-water mark of this process
// (/proc/self/clear_refs, Linux >= 4.0; returns false where that is not allowed), peak_rss_mb() is
// getrusage's ru_maxrss since then (since the start of the process if the reset failed).
bool reset_peak_rss();
double peak_rss_mb();
// CPU time (user + system) of this process so far [s]: over a run, CPU ÷ wall time is the share of a
// core the run got, which says how much other work on the machine inflated its wall-clock times.
double process_cpu_seconds();

// "a,b,,c" -> {a, b, c}: a list option's items, the empty ones left out.
std::vector<std::string> split_list(const std::string& text);
// "5,10,15" -> {5, 10, 15}: positive integers, no duplicates; throws cli::UsageError naming `option`.
std::vector<int> parse_horizons(const std::string& text, const std::string& option);
// "1/15,1/2,1,50" -> {1/15, 1/2, 1, 50}: positive numbers or fractions; throws cli::UsageError.
struct Scale {
  std::string label;  // as written, e.g. "1/15"
  double value = 1.0;
};
std::vector<Scale> parse_scales(const std::string& text, const std::string& option);

// Loads a scenario and applies a --duration override (> 0; 0 keeps the scenario's). Throws
// config::ScenarioError for a bad file, cli::UsageError for a bad duration.
config::LoadedScenario load_scenario(const std::string& path, double duration_override);
// The same scenario without its obstacles (Fig. 5, right): the world's obstacles cleared everywhere.
config::LoadedScenario without_obstacles(const config::LoadedScenario& scenario);

// The cumulative closed-loop cost (31) after each step k: Σ_{i<=k} ‖x_i − x̄_v(i)‖²_Q + ‖u_i − ū_v(i)‖²_R.
std::vector<double> cumulative_cost(const config::LoadedScenario& scenario,
                                    const control::SimulationResult<services::Model>& result);

// Runs `/usr/bin/python3 script <args...>`; returns an empty string on success, else why not.
std::string draw_figure(const std::string& python, const std::string& script, const std::vector<std::string>& args);

// The time of day, "2026-12-14 22:33", and a folder-name stamp, "20261214-223300".
std::string now_text();
std::string now_stamp();

// docs/RESULTS.md: a fixed header and one section per bench command ("table1", "fig4", "fig5"),
// each between `<!-- bench:NAME -->` and `<!-- /bench:NAME -->`. Replaces (or adds) the section
// `name` of `path` with `body`, keeps the others, and rewrites the page. Throws on I/O failure.
void update_results_page(const std::string& path, const std::string& name, const std::string& body);

// The command line as typed, for the page ("fgctl bench table1 --repeats 3").
std::string command_line(int argc, char** argv);

void write_text_file(const std::string& path, const std::string& text);  // throws std::runtime_error
std::string read_text_file(const std::string& path);                     // empty when it cannot be read

// From a run summary: steps where the governor fell back (decisions "fallback_*"), targets reached,
// and per target the time from its request to reaching r* (reach_tolerance_m), empty if never.
long fallback_steps(const record::RunSummary& summary);
int targets_reached(const record::RunSummary& summary);
std::vector<std::optional<double>> reach_times(const record::RunSummary& summary);
std::string format_reach_times(const record::RunSummary& summary);  // "0.00 · 4.35 · never s"

std::string fixed(double value, int decimals);  // printf("%.*f")
double median(std::vector<double> values);      // of a non-empty list; the mean of the middle two for an even count

}  // namespace fg::fgctl::bench
