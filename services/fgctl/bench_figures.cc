#include "services/fgctl/bench_figures.h"

#include "common/cli/args.h"
#include "common/record/run_outputs.h"
#include "services/fgctl/bench_support.h"
#include "services/fgctl/in_process_run.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace fg::fgctl {
namespace {

using bench::fixed;

const char* kDefaultScenario = "deploy/scenarios/paper_fig3.textproto";
const char* kDefaultPython = "/usr/bin/python3";  // Debian's, which sees python3-matplotlib
const char* kDefaultFiguresScript = "scripts/bench_figures.py";

std::vector<cli::OptionSpec> with_common_options(std::vector<cli::OptionSpec> options, const std::string& name) {
  std::vector<cli::OptionSpec> common{
      {"scenario", "FILE", "scenario file", kDefaultScenario},
      {"duration", "S", "override the scenario's duration [s] (0: the scenario's)", "0"},
      {"out", "DIR", "output folder", "out/bench-" + name + "-<time>"},
      {"results", "FILE",
       "rewrite the " + name + " section of this page (docs/RESULTS.md); the figure goes to figures/ beside it", ""},
      {"python", "PATH", "python with matplotlib for the figure", kDefaultPython},
      {"figures-script", "FILE", "the figure script", kDefaultFiguresScript},
      {"quiet", "", "no progress on stderr", ""}};
  options.insert(options.end(), common.begin(), common.end());
  return options;
}

// Draws the figure into out_dir/<name>.png and, with --results, copies it into figures/ beside the
// page. Returns the Markdown that shows it (or says why there is none).
std::string figure(const cli::Args& args, const std::string& name, const std::string& out_dir,
                   std::vector<std::string> script_args) {
  const std::string png = out_dir + "/" + name + ".png";
  script_args.insert(script_args.begin(), {name, "--out", png});
  const std::string failure = bench::draw_figure(args.get("python"), args.get("figures-script"), script_args);
  if (!failure.empty()) {
    std::cerr << "fgctl bench " << name << ": no figure: " << failure << '\n';
    return "(no figure: " + failure + ")\n";
  }
  if (!args.has("results")) return "![" + name + "](" + png + ")\n";
  const std::filesystem::path figures = std::filesystem::path(args.get("results")).parent_path() / "figures";
  std::filesystem::create_directories(figures);
  std::filesystem::copy_file(png, figures / (name + ".png"), std::filesystem::copy_options::overwrite_existing);
  return "![" + name + "](figures/" + name + ".png)\n";
}

std::string header(int argc, char** argv, const config::LoadedScenario& scenario) {
  std::ostringstream out;
  out << "- command: `" << bench::command_line(argc, argv) << "` (generated " << bench::now_text() << ")\n"
      << "- machine: " << bench::describe(bench::this_machine()) << "; shared with other work\n"
      << "- scenario: `" << scenario.path << "`, " << scenario.duration << " s\n";
  return out.str();
}

config::LoadedScenario load(const cli::Args& args, const std::string& command) {
  try {
    return bench::load_scenario(args.get("scenario"), args.get_double("duration"));
  } catch (const config::ScenarioError& e) {
    throw std::invalid_argument(command + ": " + e.what());
  }
}

}  // namespace

int bench_fig4(int argc, char** argv, int first) {
  cli::Args args(
      "fgctl bench fig4",
      "Fig. 4 of the paper: FG-NMPC for each N; writes N<n>/trajectory.csv and summary.json\n"
      "into --out, and the states and inputs against time for every N, with their limits\n"
      "(fig4.png, drawn by scripts/bench_figures.py).",
      with_common_options({{"horizons", "LIST", "NMPC horizons N, comma-separated", "5,10,15,40,60"}}, "fig4"));
  if (!args.parse(argc, argv, first)) return cli::kOk;
  const std::vector<int> horizons = bench::parse_horizons(args.get("horizons"), "horizons");
  config::LoadedScenario scenario;
  try {
    scenario = load(args, "fgctl bench fig4");
  } catch (const std::invalid_argument& e) {
    std::cerr << e.what() << '\n';
    return cli::kBadInput;
  }
  const std::string out_dir = args.has("out") ? args.get("out") : "out/bench-fig4-" + bench::now_stamp();
  bench::Progress progress("bench fig4", static_cast<int>(horizons.size()), !args.has("quiet"));
  std::ostringstream table;
  table << "| N | J (31) | J against r(k) | time to reach each target | fallback steps | violations | T_ave / T_max "
           "total [ms] |\n"
           "|---|---|---|---|---|---|---|\n";
  std::vector<std::string> script_args;
  long violations = 0;
  for (std::size_t i = 0; i < horizons.size(); ++i) {
    const int n = horizons[i];
    const std::string dir = out_dir + "/N" + std::to_string(n);
    std::filesystem::create_directories(dir);
    const InProcessRun run =
        run_in_process(scenario, "fg-nmpc", n, progress.run(static_cast<int>(i), "FG & NMPC N = " + std::to_string(n)));
    record::write_summary_json(run.summary, dir + "/summary.json");
    record::write_trajectory_csv<services::Model>(run.result, dir + "/trajectory.csv");
    script_args.push_back(dir);
    const auto& s = run.summary;
    violations += static_cast<long>(s.safety().violations());
    table << "| " << n << " | " << fixed(s.cost().j_cum_cl(), 0) << " | " << fixed(s.cost().j_cum_cl_target(), 0)
          << " | " << bench::format_reach_times(s) << " | " << bench::fallback_steps(s) << " | "
          << s.safety().violations() << " | " << fixed(s.timing_ms().total().mean(), 3) << " / "
          << fixed(s.timing_ms().total().max(), 3) << " |\n";
  }
  progress.done();
  const std::string shown = figure(args, "fig4", out_dir, script_args);
  std::ostringstream page;
  page
      << "## Fig. 4: states and inputs of FG & NMPC for each N\n\n"
      << header(argc, argv, scenario)
      << "- how: one in-process run of FG & NMPC per N (N_FG = " << scenario.governor.prediction_steps
      << "); the figure plots trajectory.csv of each run: y, z, φ and their rates, T and τ, with the limits of (27)\n\n"
      << table.str() << "\n"
      << shown
      << "\nThe paper's Fig. 4 shows the rise and settling times shortening and J (31) falling as N grows; the"
         " table gives ours. Every run keeps |ẏ| ≤ 3 m/s, T ∈ [0, 40] N and τ ∈ [−5, 5] N m (the violations"
         " column counts substeps outside them).\n";
  bench::write_text_file(out_dir + "/fig4.md", page.str());
  if (args.has("results")) bench::update_results_page(args.get("results"), "fig4", page.str());
  std::cout << table.str() << "outputs: " << out_dir << "/fig4.md, " << out_dir << "/N*/trajectory.csv\n";
  return violations == 0 ? cli::kOk : cli::kSafetyViolated;
}

int bench_fig5(int argc, char** argv, int first) {
  cli::Args args("fgctl bench fig5",
                 "Fig. 5 of the paper: FG-NMPC with the terminal LQR's input penalty R rescaled (the NMPC's\n"
                 "own R unchanged), on the scenario and on the same scenario without obstacles; the\n"
                 "cumulative cost (31) against time per scaling (cumulative_cost.csv, fig5.png).",
                 with_common_options(
                     {{"horizon", "N", "NMPC horizon N", "5"},
                      {"scales", "LIST", "scalings of R, comma-separated (a/b allowed)", "1/15,1/10,1/5,1/2,1,2,50"}},
                     "fig5"));
  if (!args.parse(argc, argv, first)) return cli::kOk;
  const int horizon = args.get_int("horizon");
  if (horizon < 1) throw cli::UsageError("fgctl bench fig5: --horizon must be >= 1");
  const std::vector<bench::Scale> scales = bench::parse_scales(args.get("scales"), "scales");
  config::LoadedScenario cluttered;
  try {
    cluttered = load(args, "fgctl bench fig5");
  } catch (const std::invalid_argument& e) {
    std::cerr << e.what() << '\n';
    return cli::kBadInput;
  }
  const config::LoadedScenario free = bench::without_obstacles(cluttered);
  const std::string out_dir = args.has("out") ? args.get("out") : "out/bench-fig5-" + bench::now_stamp();
  std::filesystem::create_directories(out_dir);
  bench::Progress progress("bench fig5", 2 * static_cast<int>(scales.size()), !args.has("quiet"));

  auto penalty_name = [](const bench::Scale& s) {  // "1/15" -> "R/15", "1" -> "R", "50" -> "50R"
    if (s.label.rfind("1/", 0) == 0) return "R/" + s.label.substr(2);
    return s.label == "1" ? std::string("R") : s.label + "R";
  };
  struct Outcome {
    record::RunSummary summary;
    std::vector<double> cumulative;
  };
  std::vector<Outcome> with_obstacles, without;
  int index = 0;
  long violations = 0;
  const std::vector<const config::LoadedScenario*> worlds{&cluttered, &free};
  for (const auto* world : worlds) {
    for (const auto& scale : scales) {
      config::LoadedScenario scenario = *world;
      scenario.cost.terminal_input_weight_scale = scale.value;
      const std::string name = penalty_name(scale) + (world == &free ? ", no obstacles" : ", obstacles");
      const InProcessRun run = run_in_process(scenario, "fg-nmpc", horizon, progress.run(index++, name));
      Outcome o{run.summary, bench::cumulative_cost(scenario, run.result)};
      const double j = run.summary.cost().j_cum_cl();
      if (o.cumulative.empty() || std::abs(o.cumulative.back() - j) > 1e-9 * std::max(1.0, j))
        throw std::runtime_error("cumulative cost (31) of " + name + " does not add up to the summary's J");
      violations += static_cast<long>(run.summary.safety().violations());
      (world == &free ? without : with_obstacles).push_back(std::move(o));
    }
  }
  progress.done();

  // cumulative_cost.csv: t, then one column per run ("obstacles R/15", ..., "no obstacles 50R").
  std::ostringstream csv;
  csv << "t";
  for (const char* world : {"obstacles", "no obstacles"})
    for (const auto& scale : scales) csv << "," << world << " " << penalty_name(scale);
  csv << "\n";
  const double ts = cluttered.governor.sample_time;
  for (std::size_t k = 0; k < with_obstacles.front().cumulative.size(); ++k) {
    csv << fixed(static_cast<double>(k) * ts, 3);
    for (const auto* runs : {&with_obstacles, &without})
      for (const auto& o : *runs) csv << "," << (k < o.cumulative.size() ? fixed(o.cumulative[k], 3) : std::string());
    csv << "\n";
  }
  bench::write_text_file(out_dir + "/cumulative_cost.csv", csv.str());

  std::ostringstream table;
  table << "| terminal penalty | J (31), obstacles | J against r(k), obstacles | violations | J (31), no obstacles | "
           "J against r(k), no obstacles | violations |\n|---|---|---|---|---|---|---|\n";
  std::size_t unscaled = scales.size();
  for (std::size_t i = 0; i < scales.size(); ++i) {
    if (scales[i].value == 1.0) unscaled = i;
    const auto& a = with_obstacles[i].summary;
    const auto& b = without[i].summary;
    table << "| " << penalty_name(scales[i]) << " | " << fixed(a.cost().j_cum_cl(), 0) << " | "
          << fixed(a.cost().j_cum_cl_target(), 0) << " | " << a.safety().violations() << " | "
          << fixed(b.cost().j_cum_cl(), 0) << " | " << fixed(b.cost().j_cum_cl_target(), 0) << " | "
          << b.safety().violations() << " |\n";
  }
  std::ostringstream findings;
  if (unscaled < scales.size()) {
    auto compare = [&](const std::vector<Outcome>& runs, const char* world) {
      const double j_r = runs[unscaled].summary.cost().j_cum_cl();
      std::vector<std::string> lower, higher;
      for (std::size_t i = 0; i < scales.size(); ++i) {
        if (i == unscaled) continue;
        const double change = 100.0 * (runs[i].summary.cost().j_cum_cl() - j_r) / j_r;
        (change < 0 ? lower : higher)
            .push_back(penalty_name(scales[i]) + " " + (change < 0 ? "" : "+") + fixed(change, 0) + " %");
      }
      auto list = [](const std::vector<std::string>& items) {
        std::string out;
        for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
        return out.empty() ? std::string("none") : out;
      };
      findings << "- " << world << ": J (31) against R's: lower with " << list(lower) << "; higher or equal with "
               << list(higher) << ".\n";
    };
    compare(with_obstacles, "With obstacles");
    compare(without, "Without obstacles");
  }
  const std::string shown = figure(args, "fig5", out_dir, {out_dir + "/cumulative_cost.csv"});
  std::ostringstream page;
  page << "## Fig. 5: the terminal LQR's input penalty rescaled\n\n"
       << header(argc, argv, cluttered) << "- how: FG & NMPC with N = " << horizon
       << ", the terminal law (29)-(30) computed with its input penalty scaled"
       << " (`terminal_input_weight_scale`), the NMPC's stage weights unchanged; on the scenario and on the same"
          " scenario with every obstacle removed; the cumulative cost (31) after each step\n\n"
       << table.str() << "\n"
       << findings.str() << "\n"
       << shown
       << "\nThe paper: R/5, R/2, R/10 and R/15 improve the cost markedly among the obstacles (smaller overshoots,"
          " larger obstacle DSM Δ_O), bring nothing without obstacles, and 50R loses (its oscillatory closed loop"
          " does not settle within N_FG, so the terminal energy DSM is the binding one). The findings above say"
          " which of that holds here.\n";
  bench::write_text_file(out_dir + "/fig5.md", page.str());
  if (args.has("results")) bench::update_results_page(args.get("results"), "fig5", page.str());
  std::cout << table.str() << findings.str() << "outputs: " << out_dir << "/fig5.md, " << out_dir
            << "/cumulative_cost.csv\n";
  return violations == 0 ? cli::kOk : cli::kSafetyViolated;
}

}  // namespace fg::fgctl
