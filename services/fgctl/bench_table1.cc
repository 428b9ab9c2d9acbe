#include "services/fgctl/bench_table1.h"

#include "common/cli/args.h"
#include "common/record/run_outputs.h"
#include "services/fgctl/bench_support.h"
#include "services/fgctl/in_process_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

namespace fg::fgctl {
namespace {

// Steps of Algorithm 1 that fell back because the OCP was not solved (line 23's "line 20 solved").
long solver_failed_steps(const record::RunSummary& summary) {
  const auto it = summary.decisions().find("fallback_solver_failed");
  return it == summary.decisions().end() ? 0 : static_cast<long>(it->second);
}

using bench::fixed;
using bench::median;

// Table I of the paper (Intel Core i7-10710U @ 1.10 GHz, one thread; ms) and its gain margins [%].
struct PaperColumn {
  double t_ave_total, t_max_total, t_ave_controller, t_max_controller, t_ave_governor, t_max_governor, margin_pct;
};
constexpr PaperColumn kPaperErgPsc{5.487, 16.675, 0.005, 0.066, 5.482, 16.652, 68};
std::optional<PaperColumn> paper_fg_nmpc(int horizon) {
  switch (horizon) {
    case 5:
      return PaperColumn{9.203, 29.142, 3.715, 23.35, 5.488, 6.182, 55};
    case 10:
      return PaperColumn{13.616, 81.342, 8.149, 75.678, 5.466, 6.111, 36};
    case 15:
      return PaperColumn{22.273, 255.46, 16.799, 249.78, 5.473, 6.613, 17};
    case 40:
      return PaperColumn{58.118, 810.82, 52.599, 805.48, 5.519, 6.24, 4};
    case 60:
      return PaperColumn{79.005, 1739.5, 73.49, 1734.2, 5.514, 6.826, 0};
    default:
      return std::nullopt;
  }
}

// One column of the table: a scheme run `repeats` times. Everything but the times is the same in
// every repeat (the NMPC has no deadline in-process, so the closed loop is deterministic).
struct Column {
  std::string key;   // erg-psc, fg-nmpc-5, nmpc-5
  std::string name;  // as the paper's column head
  std::string controller;
  int horizon = 0;
  record::RunSummary summary;                    // of the first repeat
  record::Stats total, controller_ms, governor;  // each statistic the median over the repeats
  long violations = 0;                           // the most in any repeat
  double peak_rss_mb = 0.0;                      // the most in any repeat
  double cpu_share = 0.0;                        // CPU ÷ wall time of the runs, the median over the repeats
  double slowest_step_t = 0.0;                   // the first repeat's slowest step: when, and its SQP iterations
  int slowest_step_iterations = 0;
  std::optional<PaperColumn> paper;
};

record::Stats median_stats(const std::vector<record::Stats>& runs) {
  auto field = [&](double (record::Stats::*get)() const) {
    std::vector<double> values;
    for (const auto& s : runs) values.push_back((s.*get)());
    return median(values);
  };
  record::Stats m;
  m.set_mean(field(&record::Stats::mean));
  m.set_p50(field(&record::Stats::p50));
  m.set_p99(field(&record::Stats::p99));
  m.set_max(field(&record::Stats::max));
  return m;
}

Column run_column(const config::LoadedScenario& scenario, const std::string& controller, int horizon, int repeats,
                  bench::Progress& progress, int* run_index, bool* rss_is_per_run) {
  Column c;
  c.controller = controller;
  c.horizon = horizon;
  const int m = scenario.governor.prediction_steps + (controller == "erg-psc" ? 0 : horizon);  // M = N + N_FG
  if (controller == "erg-psc") {
    c.key = "erg-psc";
    c.name = "ERG & PSC (M = " + std::to_string(m) + ")";
    c.paper = kPaperErgPsc;
  } else if (controller == "fg-nmpc") {
    c.key = "fg-nmpc-" + std::to_string(horizon);
    c.name = "FG & NMPC (N = " + std::to_string(horizon) + ", M = " + std::to_string(m) + ")";
    c.paper = paper_fg_nmpc(horizon);
  } else {
    c.key = "nmpc-" + std::to_string(horizon);
    c.name = "NMPC alone (N = " + std::to_string(horizon) + ")";
  }
  std::vector<record::Stats> total, controller_ms, governor;
  std::vector<double> cpu_shares;
  for (int repeat = 0; repeat < repeats; ++repeat) {
    const std::string label = c.name + (repeats > 1 ? " #" + std::to_string(repeat + 1) : "");
    *rss_is_per_run = bench::reset_peak_rss() && *rss_is_per_run;
    const auto progress_of_run = progress.run((*run_index)++, label);
    const double cpu_start = bench::process_cpu_seconds();
    const auto wall_start = std::chrono::steady_clock::now();
    const InProcessRun run = run_in_process(scenario, controller, horizon, progress_of_run);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    cpu_shares.push_back(wall > 0 ? (bench::process_cpu_seconds() - cpu_start) / wall : 1.0);
    c.peak_rss_mb = std::max(c.peak_rss_mb, bench::peak_rss_mb());
    c.violations = std::max(c.violations, static_cast<long>(run.summary.safety().violations()));
    total.push_back(run.summary.timing_ms().total());
    controller_ms.push_back(run.summary.timing_ms().nmpc());
    governor.push_back(run.summary.timing_ms().governor());
    if (repeat == 0) {
      c.summary = run.summary;
      double slowest = -1.0;
      for (const auto& step : run.result.steps) {
        const double seconds = step.record.governor_seconds + step.record.controller_seconds;
        if (seconds > slowest) {
          slowest = seconds;
          c.slowest_step_t = step.t;
          c.slowest_step_iterations = step.record.solver_iterations;
        }
      }
    }
  }
  c.cpu_share = median(cpu_shares);
  c.total = median_stats(total);
  c.controller_ms = median_stats(controller_ms);
  c.governor = median_stats(governor);
  return c;
}

// The performance gain margin to the reference column (N = 60) of Table I, "the margin for
// cumulative cost reduction": the share of J (31) that the longest horizon removes,
// (J − J_60) / J · 100 %. The paper gives no formula; this reading makes its N = 60 column 0 % and
// bounds every margin below 100 %, as its numbers are.
double gain_margin_pct(double j, double j_reference) { return j > 0 ? 100.0 * (j - j_reference) / j : 0.0; }

std::string ms_cell(double ours, std::optional<double> paper) {
  if (!paper) return fixed(ours, 3);
  char text[96];
  const double ratio = ours > 0 ? *paper / ours : 0.0;
  if (ours <= 0) std::snprintf(text, sizeof text, "%.3f / %g", ours, *paper);
  else std::snprintf(text, sizeof text, "%.3f / %g (%.*f×)", ours, *paper, ratio >= 10 ? 0 : 1, ratio);
  return text;
}

struct Field {
  std::string name, text;
  bool numeric = true;
};

std::vector<Field> csv_fields(const Column& c, double j_ref, double j_ref_target, bool rss_per_run, int repeats) {
  const auto& s = c.summary;
  const auto& p = c.paper;
  auto number = [](double v, int decimals) { return fixed(v, decimals); };
  auto paper_value = [&](double PaperColumn::*member) { return p ? fixed((*p).*member, 3) : std::string(); };
  std::vector<Field> f{
      {"scheme", c.name, false},
      {"controller", c.controller, false},
      {"horizon", std::to_string(c.horizon)},
      {"steps", std::to_string(s.steps())},
      {"repeats", std::to_string(repeats)},
      {"t_ave_total_ms", number(c.total.mean(), 4)},
      {"t_max_total_ms", number(c.total.max(), 4)},
      {"p50_total_ms", number(c.total.p50(), 4)},
      {"p99_total_ms", number(c.total.p99(), 4)},
      {"t_ave_controller_ms", number(c.controller_ms.mean(), 4)},
      {"t_max_controller_ms", number(c.controller_ms.max(), 4)},
      {"t_ave_governor_ms", number(c.governor.mean(), 4)},
      {"t_max_governor_ms", number(c.governor.max(), 4)},
      {"p50_governor_ms", number(c.governor.p50(), 4)},
      {"p99_governor_ms", number(c.governor.p99(), 4)},
      {"sqp_iterations_mean", number(s.solver_iterations().mean(), 2)},
      {"sqp_iterations_max", number(s.solver_iterations().max(), 0)},
      {"fallback_steps", std::to_string(bench::fallback_steps(s))},
      {"fallback_solver_failed", std::to_string(solver_failed_steps(s))},
      {"violations", std::to_string(c.violations)},
      {"min_clearance_m", number(s.safety().min_clearance_m(), 4)},
      {"j_cum_cl", number(s.cost().j_cum_cl(), 1)},
      {"j_cum_cl_target", number(s.cost().j_cum_cl_target(), 1)},
      {"gain_margin_pct", number(gain_margin_pct(s.cost().j_cum_cl(), j_ref), 1)},
      {"gain_margin_target_pct", number(gain_margin_pct(s.cost().j_cum_cl_target(), j_ref_target), 1)},
      {"targets_reached", std::to_string(bench::targets_reached(s))},
      {"targets", std::to_string(s.targets_size())},
  };
  const auto times = bench::reach_times(s);
  for (std::size_t i = 0; i < times.size(); ++i)
    f.push_back({"reach_time_s_" + std::to_string(i + 1), times[i] ? number(*times[i], 2) : "", true});
  f.push_back({rss_per_run ? "peak_rss_mb" : "process_peak_rss_mb", number(c.peak_rss_mb, 1)});
  f.push_back({"cpu_share_pct", number(100.0 * c.cpu_share, 0)});
  f.push_back({"paper_t_ave_total_ms", paper_value(&PaperColumn::t_ave_total)});
  f.push_back({"paper_t_max_total_ms", paper_value(&PaperColumn::t_max_total)});
  f.push_back({"paper_t_ave_controller_ms", paper_value(&PaperColumn::t_ave_controller)});
  f.push_back({"paper_t_max_controller_ms", paper_value(&PaperColumn::t_max_controller)});
  f.push_back({"paper_t_ave_governor_ms", paper_value(&PaperColumn::t_ave_governor)});
  f.push_back({"paper_t_max_governor_ms", paper_value(&PaperColumn::t_max_governor)});
  f.push_back({"paper_gain_margin_pct", p ? fixed(p->margin_pct, 0) : ""});
  return f;
}

std::string csv_quote(const std::string& text) {
  if (text.find_first_of(",\"") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char ch : text) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return quoted + "\"";
}

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

// The speed goals (docs/RESULTS.md), each as a ratio. Returns Markdown rows.
struct Goal {
  std::string what;
  double ours, limit, paper;
  std::string bound;  // what the slowest step was, for a miss
};

std::string goal_row(const Goal& g) {
  const bool pass = g.ours <= g.limit;
  char text[512];
  std::snprintf(text, sizeof text, "| %s | %.3f ms | ≤ %g ms | %.2f | %.0f× | %s |", g.what.c_str(), g.ours, g.limit,
                g.ours / g.limit, g.paper / g.ours,
                pass ? "PASS"
                     : ("MISS by " + fixed(g.ours - g.limit, 3) + " ms (" + fixed(g.ours / g.limit, 2) +
                        "× the limit); " + g.bound)
                           .c_str());
  return text;
}

std::string slowest_step_text(const Column& c) {
  return "the slowest step (t = " + fixed(c.slowest_step_t, 2) + " s) took " +
         std::to_string(c.slowest_step_iterations) +
         " SQP iterations (limit 15); build/bench/sqp_step_bench gives the time per iteration for each N";
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

}  // namespace

int bench_table1(int argc, char** argv, int first) {
  cli::Args args("fgctl bench table1",
                 "Runs ERG+PSC (M = N_FG) and FG-NMPC for each N (M = N + N_FG) in one process and prints\n"
                 "Table I of the paper beside ours: T_ave and T_max of total, controller and governor, the\n"
                 "gain margin to the longest N from (31), and what the paper lacks (p50/p99, SQP iterations,\n"
                 "fallback steps, violations, cost against the target, time to reach each target, peak RSS).\n"
                 "Writes table1.md and table1.csv into --out; with --results FILE rewrites the Table I\n"
                 "section of FILE (docs/RESULTS.md). Times are medians over --repeats runs of each column.",
                 {{"scenario", "FILE", "scenario file", "deploy/scenarios/paper_fig3.textproto"},
                  {"horizons", "LIST", "NMPC horizons N, comma-separated", "5,10,15,40,60"},
                  {"duration", "S", "override the scenario's duration [s] (0: the scenario's)", "0"},
                  {"repeats", "R", "runs per column; times are the medians", "3"},
                  {"nmpc-alone", "", "also run the NMPC alone (v = r) for each N", ""},
                  {"out", "DIR", "output folder", "out/bench-table1-<time>"},
                  {"results", "FILE", "rewrite the Table I section of this page (docs/RESULTS.md)", ""},
                  {"json", "", "print the rows as JSON instead of the table", ""},
                  {"quiet", "", "no progress on stderr", ""}});
  if (!args.parse(argc, argv, first)) return cli::kOk;
  const std::vector<int> horizons = bench::parse_horizons(args.get("horizons"), "horizons");
  const int repeats = args.get_int("repeats");
  if (repeats < 1) throw cli::UsageError("fgctl bench table1: --repeats must be >= 1");
  const double duration = args.get_double("duration");
  config::LoadedScenario scenario;
  try {
    scenario = bench::load_scenario(args.get("scenario"), duration);
  } catch (const config::ScenarioError& e) {
    std::cerr << "fgctl bench table1: " << e.what() << '\n';
    return cli::kBadInput;
  }
  const std::string out_dir = args.has("out") ? args.get("out") : "out/bench-table1-" + bench::now_stamp();
  std::filesystem::create_directories(out_dir);
  const bool nmpc_alone = args.has("nmpc-alone");

  const int runs =
      repeats * (1 + static_cast<int>(horizons.size())) + (nmpc_alone ? static_cast<int>(horizons.size()) : 0);
  bench::Progress progress("bench table1", runs, !args.has("quiet"));
  int run_index = 0;
  bool rss_per_run = true;
  std::vector<Column> columns;
  columns.push_back(run_column(scenario, "erg-psc", 0, repeats, progress, &run_index, &rss_per_run));
  for (int n : horizons)
    columns.push_back(run_column(scenario, "fg-nmpc", n, repeats, progress, &run_index, &rss_per_run));
  std::vector<Column> alone;
  if (nmpc_alone)
    for (int n : horizons) alone.push_back(run_column(scenario, "nmpc", n, 1, progress, &run_index, &rss_per_run));
  progress.done();
  for (const auto& c : columns) record::write_summary_json(c.summary, out_dir + "/summary-" + c.key + ".json");

  // The reference of the gain margin: N = 60 as in the paper, else the longest N run.
  const Column* reference = &columns.back();
  for (const auto& c : columns)
    if (c.controller == "fg-nmpc" && (c.horizon == 60 || (reference->horizon != 60 && c.horizon > reference->horizon)))
      reference = &c;
  const double j_ref = reference->summary.cost().j_cum_cl();
  const double j_ref_target = reference->summary.cost().j_cum_cl_target();
  const std::string ref_name = "N = " + std::to_string(reference->horizon);

  // table1.csv, and the JSON rows.
  std::string csv, json = "[";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const auto fields = csv_fields(columns[i], j_ref, j_ref_target, rss_per_run, repeats);
    std::vector<std::string> names, values, members;
    for (const auto& f : fields) {
      names.push_back(f.name);
      values.push_back(csv_quote(f.text));
      members.push_back(json_string(f.name) + ": " +
                        (f.text.empty() ? "null"
                         : f.numeric    ? f.text
                                        : json_string(f.text)));
    }
    if (i == 0) csv += join(names, ",") + "\n";
    csv += join(values, ",") + "\n";
    json += std::string(i ? ",\n " : "\n ") + "{" + join(members, ", ") + "}";
  }
  json += "\n]\n";
  bench::write_text_file(out_dir + "/table1.csv", csv);

  // Table I in the paper's shape: one column per scheme, one row per quantity.
  std::ostringstream md;
  md << "| | "
     << join(
            [&] {
              std::vector<std::string> heads;
              for (const auto& c : columns) heads.push_back(c.name);
              return heads;
            }(),
            " | ")
     << " |\n|---|";
  for (std::size_t i = 0; i < columns.size(); ++i) md << "---|";
  md << "\n";
  auto row = [&](const std::string& label, const std::function<std::string(const Column&)>& cell) {
    md << "| " << label;
    for (const auto& c : columns) md << " | " << cell(c);
    md << " |\n";
  };
  auto paper = [](const Column& c, double PaperColumn::*member) {
    return c.paper ? std::optional<double>((*c.paper).*member) : std::nullopt;
  };
  row("**total** T_ave [ms]",
      [&](const Column& c) { return ms_cell(c.total.mean(), paper(c, &PaperColumn::t_ave_total)); });
  row("**total** T_max [ms]",
      [&](const Column& c) { return ms_cell(c.total.max(), paper(c, &PaperColumn::t_max_total)); });
  row("**controller** (PSC or NMPC) T_ave [ms]",
      [&](const Column& c) { return ms_cell(c.controller_ms.mean(), paper(c, &PaperColumn::t_ave_controller)); });
  row("**controller** (PSC or NMPC) T_max [ms]",
      [&](const Column& c) { return ms_cell(c.controller_ms.max(), paper(c, &PaperColumn::t_max_controller)); });
  row("**governor** (ERG or FG) T_ave [ms]",
      [&](const Column& c) { return ms_cell(c.governor.mean(), paper(c, &PaperColumn::t_ave_governor)); });
  row("**governor** (ERG or FG) T_max [ms]",
      [&](const Column& c) { return ms_cell(c.governor.max(), paper(c, &PaperColumn::t_max_governor)); });
  row("**performance gain margin to " + ref_name + "** [%], (J − J_ref) / J of (31)", [&](const Column& c) {
    return fixed(gain_margin_pct(c.summary.cost().j_cum_cl(), j_ref), 0) +
           (c.paper ? " / " + fixed(c.paper->margin_pct, 0) : std::string());
  });
  row("total p50 / p99 [ms]",
      [](const Column& c) { return fixed(c.total.p50(), 3) + " / " + fixed(c.total.p99(), 3); });
  row("governor p50 / p99 [ms]",
      [](const Column& c) { return fixed(c.governor.p50(), 3) + " / " + fixed(c.governor.p99(), 3); });
  row("SQP iterations per step, mean / max", [](const Column& c) {
    return c.controller == "erg-psc"
               ? std::string("–")
               : fixed(c.summary.solver_iterations().mean(), 1) + " / " + fixed(c.summary.solver_iterations().max(), 0);
  });
  row("fallback steps", [](const Column& c) { return std::to_string(bench::fallback_steps(c.summary)); });
  row("of them: the OCP not solved (fallback_solver_failed)",
      [](const Column& c) { return std::to_string(solver_failed_steps(c.summary)); });
  row("**violations** (substeps)", [](const Column& c) { return std::to_string(c.violations); });
  row("min clearance [m]", [](const Column& c) { return fixed(c.summary.safety().min_clearance_m(), 3); });
  row("J (31), against v(k)", [](const Column& c) { return fixed(c.summary.cost().j_cum_cl(), 0); });
  row("J against the target r(k)", [](const Column& c) { return fixed(c.summary.cost().j_cum_cl_target(), 0); });
  row("gain margin to " + ref_name + " against r(k) [%]",
      [&](const Column& c) { return fixed(gain_margin_pct(c.summary.cost().j_cum_cl_target(), j_ref_target), 0); });
  row("targets reached", [](const Column& c) {
    return std::to_string(bench::targets_reached(c.summary)) + " / " + std::to_string(c.summary.targets_size());
  });
  row("time to reach each target", [](const Column& c) { return bench::format_reach_times(c.summary); });
  row(rss_per_run ? "peak RSS of the run [MB]" : "peak RSS of the process so far [MB]",
      [](const Column& c) { return fixed(c.peak_rss_mb, 1); });
  row("CPU share of the run [%] (100: a whole core)", [](const Column& c) { return fixed(100.0 * c.cpu_share, 0); });
  const std::string table = md.str();

  // The speed goals (docs/RESULTS.md), as ratios.
  std::vector<Goal> goals;
  double worst_governor = 0.0, worst_governor_paper = 0.0;
  std::string worst_governor_name;
  for (const auto& c : columns) {
    if (c.controller == "fg-nmpc" && c.horizon == 5) {
      goals.push_back({"FG & NMPC N = 5: total T_ave", c.total.mean(), 0.5, 9.203, slowest_step_text(c)});
      goals.push_back({"FG & NMPC N = 5: total T_max", c.total.max(), 2.0, 29.142, slowest_step_text(c)});
    }
    if (c.governor.mean() > worst_governor) {
      worst_governor = c.governor.mean();
      worst_governor_paper = c.paper ? c.paper->t_ave_governor : 5.5;
      worst_governor_name = c.name;
    }
  }
  goals.push_back({"governor T_ave, slowest column (" + worst_governor_name + ")", worst_governor, 0.1,
                   worst_governor_paper, "see build/bench/governor_bench (DSM, NF)"});
  for (const auto& c : columns)
    if (c.controller == "fg-nmpc" && c.horizon == 60)
      goals.push_back({"FG & NMPC N = 60: total T_max (real time at 20 Hz: 50 ms)", c.total.max(), 25.0, 1739.5,
                       slowest_step_text(c)});
  std::ostringstream goal_md;
  goal_md << "| goal | ours | limit | ours ÷ limit | paper ÷ ours | verdict |\n|---|---|---|---|---|---|\n";
  for (const auto& g : goals) goal_md << goal_row(g) << "\n";

  // Where ours differs from the paper, from the numbers of this run.
  std::vector<const Column*> fg;
  for (const auto& c : columns)
    if (c.controller == "fg-nmpc") fg.push_back(&c);
  std::sort(fg.begin(), fg.end(), [](const Column* a, const Column* b) { return a->horizon < b->horizon; });
  std::ostringstream notes;
  long all_violations = 0;
  for (const auto& c : columns) all_violations += c.violations;
  notes << "- **Violations:** "
        << (all_violations == 0 ? "zero in every column and every repeat."
                                : std::to_string(all_violations) + " substeps in all (see the row).")
        << "\n";
  if (!fg.empty()) {
    double lo = 1e300, hi = 0.0, p50_lo = 1e300, p50_hi = 0.0;
    for (const auto* c : fg) {
      lo = std::min(lo, c->governor.mean());
      hi = std::max(hi, c->governor.mean());
      p50_lo = std::min(p50_lo, c->governor.p50());
      p50_hi = std::max(p50_hi, c->governor.p50());
    }
    notes << "- **Governor against N:** T_ave from " << fixed(lo, 3) << " to " << fixed(hi, 3) << " ms (max ÷ min "
          << fixed(hi / lo, 2)
          << "): " << (hi / lo <= 1.5 ? "flat in N, as in the paper" : "not flat in N, unlike the paper")
          << ". Its work, one DSM over N_FG = " << scenario.governor.prediction_steps
          << " steps from ξ(N|k), does not depend on N; its p50 is " << fixed(p50_lo, 3) << " to " << fixed(p50_hi, 3)
          << " ms. Where the CPU share row is below 100 %, other work on the machine took the core and inflated the"
             " wall-clock times (the means and maxima most).\n";
    bool rising = true;
    std::vector<std::string> controller_times;
    for (std::size_t i = 0; i < fg.size(); ++i) {
      controller_times.push_back("N = " + std::to_string(fg[i]->horizon) + ": " +
                                 fixed(fg[i]->controller_ms.mean(), 3));
      if (i > 0 && fg[i]->controller_ms.mean() < fg[i - 1]->controller_ms.mean()) rising = false;
    }
    const Column& shortest = *fg.front();
    const Column& longest = *fg.back();
    notes << "- **Controller against N:** T_ave " << join(controller_times, ", ")
          << " ms: " << (rising ? "rising with N, as in the paper." : "not monotone in N, unlike the paper.");
    if (fg.size() > 1)
      notes << " From N = " << shortest.horizon << " to N = " << longest.horizon << " ("
            << fixed(1.0 * longest.horizon / shortest.horizon, 1) << "× the stages) T_ave grows "
            << fixed(longest.controller_ms.mean() / shortest.controller_ms.mean(), 1)
            << "× and the SQP iterations per step " << fixed(shortest.summary.solver_iterations().mean(), 1) << " → "
            << fixed(longest.summary.solver_iterations().mean(), 1)
            << "; the QP's Riccati recursion is linear in N. The paper's T_max grows 74× from N = 5 to 60.";
    notes << "\n";
    bool margin_falls = true, erg_largest = true;
    std::vector<std::string> margins;
    const double erg_margin = gain_margin_pct(columns.front().summary.cost().j_cum_cl(), j_ref);
    for (std::size_t i = 0; i < fg.size(); ++i) {
      const double mi = gain_margin_pct(fg[i]->summary.cost().j_cum_cl(), j_ref);
      margins.push_back("N = " + std::to_string(fg[i]->horizon) + ": " + fixed(mi, 0) + " %");
      if (i > 0 && mi > gain_margin_pct(fg[i - 1]->summary.cost().j_cum_cl(), j_ref) + 1e-9) margin_falls = false;
      if (mi > erg_margin) erg_largest = false;
    }
    notes
        << "- **Gain margin (31):** ERG & PSC " << fixed(erg_margin, 0) << " %, " << join(margins, ", ") << ". "
        << (margin_falls && erg_largest
                ? "It falls with N and ERG & PSC's is the largest, as in the paper."
                : std::string(margin_falls ? "It falls with N" : "It does not fall monotonically with N") +
                      (erg_largest ? " and ERG & PSC's is the largest" : " and ERG & PSC's is not the largest") +
                      ", unlike the paper. (31) measures x and u against the auxiliary reference v(k), not the"
                      " target: a governor that moves v cautiously keeps x near x̄_v(k) and scores a low J while it"
                      " makes slow progress, while a scheme that lets v run ahead of x scores a higher J against v even"
                      " when it reaches the targets sooner. The paper's layout of the obstacles is not given, so its J "
                      "cannot be"
                      " matched either; the rows against the target r(k) and the time to reach each target say how"
                      " fast each scheme delivers the mission.")
        << "\n";
    std::vector<std::string> target_costs;
    for (const auto* c : fg)
      target_costs.push_back("N = " + std::to_string(c->horizon) + ": " +
                             fixed(c->summary.cost().j_cum_cl_target(), 0));
    notes << "- **Cost against the target r(k):** ERG & PSC "
          << fixed(columns.front().summary.cost().j_cum_cl_target(), 0) << ", " << join(target_costs, ", ") << ".\n";
  }
  // Targets a column did not reach within the tolerance before the next one was requested.
  std::vector<std::string> missed;
  bool only_erg_missed = true;
  for (const auto& c : columns)
    for (const auto& t : c.summary.targets())
      if (t.reached_at_s().has_null_value()) {
        only_erg_missed = only_erg_missed && c.controller == "erg-psc";
        missed.push_back(c.name + ": [" + fixed(t.r(0), 2) + ", " + fixed(t.r(1), 2) + "] (requested at " +
                         fixed(t.requested_at_s(), 2) + " s), " + fixed(t.final_error_m(), 4) + " m from r* when the" +
                         " next target came or the run ended");
      }
  if (!missed.empty()) {
    notes << "- **Targets not reached within " << fixed(columns.front().summary.reach_tolerance_m(), 2)
          << " m in time:** " << join(missed, "; ") << ".";
    if (only_erg_missed)
      notes << " Each scheme only ever moves v where its DSM allows; ERG & PSC's DSM runs from x(k) itself (no NMPC"
               " segment in front of it), so it is the most cautious near the |ẏ| bound, where the DSM's check between"
               " samples (inter_sample.h, beyond the paper) tightens it further: it still closes in, more slowly.";
    notes << "\n";
  }
  notes << "- **Absolute speed:** the paper's times are from an Intel Core i7-10710U with its SQP; ours use a"
           " Riccati-structured interior-point QP, fixed-size Eigen types and closed-form DSM terms, on the"
           " machine above. A ratio (paper ÷ ours) mixes machine and implementation.\n";

  std::ostringstream alone_md;
  if (!alone.empty()) {
    alone_md << "| N | violations | min clearance [m] | targets reached | time to reach each target | T_ave / T_max "
                "NMPC [ms] |\n"
                "|---|---|---|---|---|---|\n";
    for (const auto& c : alone)
      alone_md << "| " << c.horizon << " | " << c.violations << " | " << fixed(c.summary.safety().min_clearance_m(), 3)
               << " | " << bench::targets_reached(c.summary) << " / " << c.summary.targets_size() << " | "
               << bench::format_reach_times(c.summary) << " | " << fixed(c.controller_ms.mean(), 3) << " / "
               << fixed(c.controller_ms.max(), 3) << " |\n";
  }

  const bench::Machine machine = bench::this_machine();
  std::ostringstream page;
  page << "## Table I\n\n"
       << "- command: `" << bench::command_line(argc, argv) << "` (generated " << bench::now_text() << ")\n"
       << "- machine: " << bench::describe(machine) << "; one thread; shared with other work, so times are noisy\n"
       << "- paper's machine: Intel Core i7-10710U @ 1.10 GHz, one thread\n"
       << "- scenario: `" << scenario.path << "`, " << scenario.duration << " s = " << columns.front().summary.steps()
       << " steps of " << scenario.governor.sample_time
       << " s (our layout of Fig. 3; the paper does not give its obstacles)\n"
       << "- times: per control step, wall clock (steady_clock) around the governor and the controller; each statistic"
          " is "
       << (repeats > 1 ? "the median over " + std::to_string(repeats) + " runs of its column"
                       : std::string("from one run"))
       << "; a cell reads ours / the paper's (paper ÷ ours)\n"
       << "- gain margin: (J − J_ref) / J of (31) with J_ref the " << ref_name
       << " column (the paper's \"margin for cumulative cost reduction\"; it gives no formula); ours / the paper's\n"
       << "- memory: "
       << (rss_per_run ? "peak RSS (getrusage ru_maxrss) of each run, the kernel's high-water mark reset before it"
                       : "peak RSS (getrusage ru_maxrss) of the process so far (the reset was not allowed)")
       << "\n\n"
       << table << "\n### Speed goals (docs/RESULTS.md)\n\n"
       << goal_md.str() << "\n### Where ours differs from the paper, and why\n\n"
       << notes.str();
  if (!alone.empty())
    page << "\n### The NMPC alone (v = r)\n\nThe paper: \"a pure NMPC law without FG cannot find feasible trajectories "
            "for"
            " the far reference r\", even with N = 60. Ours, applying whatever its solver returns:\n\n"
         << alone_md.str();
  bench::write_text_file(out_dir + "/table1.md", page.str());
  if (args.has("results")) bench::update_results_page(args.get("results"), "table1", page.str());

  if (args.has("json")) std::cout << json;
  else
    std::cout << table << "\n"
              << goal_md.str() << "\noutputs: " << out_dir << "/table1.md, " << out_dir << "/table1.csv"
              << (args.has("results") ? ", " + args.get("results") : std::string()) << "\n";
  // The NMPC alone is expected to violate constraints: only the governed columns set the exit code.
  return all_violations == 0 ? cli::kOk : cli::kSafetyViolated;
}

}  // namespace fg::fgctl
