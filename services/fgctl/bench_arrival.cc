#include "services/fgctl/bench_arrival.h"

#include "common/cli/args.h"
#include "common/config/scenario.h"
#include "services/fgctl/arrival_worlds.h"
#include "services/fgctl/bench_support.h"
#include "services/fgctl/in_process_run.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fg::fgctl {
namespace {

// A target counts as a permanent stall when it was not reached and v moved less than this over the
// last kStallSeconds before the next target [m].
constexpr double kStallMotion = 0.05;
constexpr double kStallSeconds = 3.0;

struct FieldMode {
  std::string name;
  control::NavigationFieldMode mode;
};
const std::vector<FieldMode> kFieldModes{{"committed", control::NavigationFieldMode::kCommittedSide},
                                         {"worst-case", control::NavigationFieldMode::kWorstCase},
                                         {"summed", control::NavigationFieldMode::kSummed}};

struct Law {
  std::string controller;
  int horizon = 0;
  std::string name() const { return controller == "erg-psc" ? "ERG+PSC" : "FG-NMPC N = " + std::to_string(horizon); }
};

// What one run of one world gave, per target after the start.
struct Outcome {
  int targets = 0, reached = 0, stalled = 0;
  long violations = 0, fallback = 0, held = 0, steps = 0;
  std::vector<double> ratios;  // time to target ÷ (shortest way ÷ speed limit), reached targets
};

Outcome judge(const ArrivalWorld& world, const InProcessRun& run, double speed) {
  Outcome o;
  const auto& s = run.summary;
  o.violations = s.safety().violations();
  o.fallback = bench::fallback_steps(s);
  o.steps = s.steps();
  const auto decisions = s.decisions();
  o.held = decisions.count("held") ? decisions.at("held") : 0;
  const double ts = s.ts_s();
  for (int i = 1; i < s.targets_size(); ++i) {
    const auto& t = s.targets(i);
    ++o.targets;
    if (!t.reached_at_s().has_null_value()) {
      ++o.reached;
      const double lower_bound = world.shortest_path_m[static_cast<std::size_t>(i - 1)] / speed;
      o.ratios.push_back((t.reached_at_s().number_value() - t.requested_at_s()) / lower_bound);
      continue;
    }
    // Not reached: did v stop for good before the next target?
    const double until = i + 1 < s.targets_size() ? s.targets(i + 1).requested_at_s() : 1e300;
    const auto& steps = run.result.steps;
    int last = -1;
    for (int k = 0; k < static_cast<int>(steps.size()); ++k)
      if (steps[static_cast<std::size_t>(k)].t < until - 1e-9) last = k;
    const int window = static_cast<int>(kStallSeconds / ts);
    if (last >= window) {
      const auto& a = steps[static_cast<std::size_t>(last - window)].record.v;
      const auto& b = steps[static_cast<std::size_t>(last)].record.v;
      if ((a - b).norm() < kStallMotion) ++o.stalled;
    }
  }
  return o;
}

struct Tally {
  int runs = 0, targets = 0, reached = 0, stalled = 0;
  long violations = 0, fallback = 0, held = 0, steps = 0;
  std::vector<double> ratios;
  void add(const Outcome& o) {
    ++runs;
    targets += o.targets;
    reached += o.reached;
    stalled += o.stalled;
    violations += o.violations;
    fallback += o.fallback;
    held += o.held;
    steps += o.steps;
    ratios.insert(ratios.end(), o.ratios.begin(), o.ratios.end());
  }
  std::string arrival() const {
    return targets == 0 ? "–"
                        : bench::fixed(100.0 * reached / targets, 1) + " % (" + std::to_string(reached) + "/" +
                              std::to_string(targets) + ")";
  }
  std::string median_ratio() const { return ratios.empty() ? "–" : bench::fixed(bench::median(ratios), 2); }
};

std::string world_group(const ArrivalWorld& w) {
  return std::string(world_kind_name(w.kind)) +
         (w.sensing_radius > 0.0 ? ", sensed " + bench::fixed(w.sensing_radius, 1) + " m" : ", known");
}

}  // namespace

int bench_arrival(int argc, char** argv, int first) {
  cli::Args args("fgctl bench arrival",
                 "Arrival on seeded families of worlds: for each world kind (circles, ellipses, boxes,\n"
                 "polygons, dense, walls) and sensing radius, --worlds worlds with a start and three\n"
                 "targets, each reachable from the one before (checked on a grid of V_delta's free space).\n"
                 "Each world is flown in process by every controller and navigation field mode; per world kind:\n"
                 "the targets reached, violations, the time to each target over its lower bound (shortest\n"
                 "free way / speed limit), fallback and held steps. The same --seed gives the same worlds.",
                 {{"worlds", "N", "worlds per kind and sensing radius", "10"},
                  {"seed", "S", "first seed (world i of a kind has seed S + i)", "1"},
                  {"kinds", "LIST", "world kinds, comma-separated", "circles,ellipses,boxes,polygons,dense,walls"},
                  {"sensing", "LIST", "sensing radii [m], comma-separated (0: the whole map known)", "0,2.5"},
                  {"controllers", "LIST", "erg-psc and/or fg-nmpc", "erg-psc,fg-nmpc"},
                  {"horizons", "LIST", "FG-NMPC horizons N", "5,20"},
                  {"nf-modes", "LIST", "navigation field modes: committed, worst-case (25), summed (24)",
                   "committed,worst-case,summed"},
                  {"write-scenarios", "DIR", "write every world's scenario file into DIR", ""},
                  {"out", "DIR", "output folder", "out/bench-arrival-<time>"},
                  {"results", "FILE", "replace the arrival section of this page (docs/RESULTS.md)", ""},
                  {"quiet", "", "no progress on stderr", ""}});
  if (!args.parse(argc, argv, first)) return cli::kOk;
  const int count = args.get_int("worlds");
  if (count < 1 || count > 1000) throw cli::UsageError("fgctl bench arrival: --worlds must be in [1, 1000]");
  const int seed = args.get_int("seed");
  if (seed < 0) throw cli::UsageError("fgctl bench arrival: --seed must be >= 0");
  std::vector<WorldKind> kinds;
  for (const auto& name : bench::split_list(args.get("kinds"))) {
    WorldKind kind;
    if (!parse_world_kind(name, &kind)) throw cli::UsageError("fgctl bench arrival: unknown world kind '" + name + "'");
    kinds.push_back(kind);
  }
  std::vector<double> sensing;
  for (const auto& text : bench::split_list(args.get("sensing"))) {
    char* end = nullptr;
    const double radius = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(radius >= 0.0) || radius > 100.0)
      throw cli::UsageError("fgctl bench arrival: --sensing: '" + text + "' is not a radius in [0, 100] m");
    sensing.push_back(radius);
  }
  std::vector<Law> laws;
  for (const auto& controller : bench::split_list(args.get("controllers"))) {
    if (controller == "erg-psc") laws.push_back({controller, 0});
    else if (controller == "fg-nmpc")
      for (int n : bench::parse_horizons(args.get("horizons"), "horizons")) laws.push_back({controller, n});
    else throw cli::UsageError("fgctl bench arrival: --controllers: '" + controller + "' (known: erg-psc, fg-nmpc)");
  }
  std::vector<FieldMode> modes;
  for (const auto& name : bench::split_list(args.get("nf-modes"))) {
    const auto it =
        std::find_if(kFieldModes.begin(), kFieldModes.end(), [&](const FieldMode& m) { return m.name == name; });
    if (it == kFieldModes.end()) throw cli::UsageError("fgctl bench arrival: --nf-modes: unknown mode '" + name + "'");
    modes.push_back(*it);
  }
  if (kinds.empty() || sensing.empty() || laws.empty() || modes.empty())
    throw cli::UsageError("fgctl bench arrival: every list option needs at least one item");
  const std::string out_dir = args.has("out") ? args.get("out") : "out/bench-arrival-" + bench::now_stamp();
  std::filesystem::create_directories(out_dir);

  std::vector<ArrivalWorld> worlds;
  for (WorldKind kind : kinds)
    for (double radius : sensing)
      for (int i = 0; i < count; ++i)
        worlds.push_back(generate_arrival_world(kind, static_cast<std::uint64_t>(seed + i), radius));
  if (args.has("write-scenarios")) {
    std::filesystem::create_directories(args.get("write-scenarios"));
    for (const auto& w : worlds)
      bench::write_text_file(args.get("write-scenarios") + "/" + w.name + ".textproto", w.text);
  }

  const int runs = static_cast<int>(worlds.size() * laws.size() * modes.size());
  bench::Progress progress("arrival", runs, !args.has("quiet"));
  std::map<std::string, std::map<std::string, Tally>> tallies;  // [mode + law][world group]
  std::map<std::string, Tally> a6, walls;                       // [mode + law]
  std::ostringstream failures, jsonl;
  int index = 0;
  for (const auto& world : worlds) {
    config::LoadedScenario scenario = config::parse_scenario(world.text, world.name);
    for (const auto& mode : modes)
      for (const auto& law : laws) {
        scenario.governor.nf_mode = mode.mode;
        const std::string config = mode.name + " | " + law.name();
        const InProcessRun run =
            run_in_process(scenario, law.controller, law.horizon, progress.run(index++, world.name + " " + config));
        const Outcome o = judge(world, run, scenario.vehicle.lateral_speed_max);
        tallies[config][world_group(world)].add(o);
        (satisfies_assumption_6(world.kind) ? a6 : walls)[config].add(o);
        jsonl << "{\"world\": \"" << world.name << "\", \"nf_mode\": \"" << mode.name << "\", \"controller\": \""
              << law.controller << "\", \"horizon\": " << law.horizon << ", \"targets\": " << o.targets
              << ", \"reached\": " << o.reached << ", \"stalled\": " << o.stalled
              << ", \"violations\": " << o.violations << ", \"fallback_steps\": " << o.fallback
              << ", \"held_steps\": " << o.held << "}\n";
        if (o.reached < o.targets || o.violations > 0)
          failures << "- `" << world.name << "`, " << config << ": " << o.reached << " of " << o.targets << " targets, "
                   << o.stalled << " stalled, " << o.violations << " violations\n";
      }
  }
  progress.done();
  bench::write_text_file(out_dir + "/runs.jsonl", jsonl.str());

  std::ostringstream page;
  page
      << "## Arrival on seeded worlds\n\n"
      << "- command: `" << bench::command_line(argc, argv) << "` (generated " << bench::now_text() << ")\n"
      << "- machine: " << bench::describe(bench::this_machine()) << "\n"
      << "- worlds: " << count << " per kind and sensing radius, seeds " << seed << " to " << seed + count - 1
      << "; a 10 m × 10 m field, a start and three targets, each reachable from the one before through V_δ's free space"
         " (a 5 cm grid); `--write-scenarios DIR` writes them as scenario files\n"
      << "- arrival: within 0.05 m of r* before the next target; t / t_lb: time to the target over the shortest free "
         "way"
         " (the grid's 16-neighbour path, at most 2.7 % longer than the shortest) flown at 3 m/s; a stall: a target not"
         " reached with v moving less than "
      << kStallMotion << " m over the " << kStallSeconds << " s before the next one\n\n";
  page << "| navigation field | controller | Assumption 6 worlds: arrived | violations | median t / t_lb | walls: "
          "arrived | stalls |"
          " violations |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& mode : modes)
    for (const auto& law : laws) {
      const std::string config = mode.name + " | " + law.name();
      const Tally& a = a6[config];
      const Tally& w = walls[config];
      page << "| " << mode.name << " | " << law.name() << " | " << a.arrival() << " | " << a.violations << " | "
           << a.median_ratio() << " | " << w.arrival() << " | " << w.stalled << " | " << w.violations << " |\n";
    }
  page << "\nPer world kind (arrived, median t / t_lb, violations, fallback and held steps per run):\n\n";
  for (const auto& mode : modes) {
    page << "\n### Navigation field: " << mode.name << "\n\n| worlds |";
    for (const auto& law : laws) page << " " << law.name() << " |";
    page << "\n|---|";
    for (std::size_t i = 0; i < laws.size(); ++i) page << "---|";
    page << "\n";
    std::vector<std::string> groups;
    for (const auto& w : worlds)
      if (std::find(groups.begin(), groups.end(), world_group(w)) == groups.end()) groups.push_back(world_group(w));
    for (const auto& group : groups) {
      page << "| " << group << " |";
      for (const auto& law : laws) {
        const Tally& t = tallies[mode.name + " | " + law.name()][group];
        page << " " << t.arrival() << ", " << t.median_ratio() << ", " << t.violations << " viol., "
             << bench::fixed(t.runs ? static_cast<double>(t.fallback) / t.runs : 0.0, 0) << " fb, "
             << bench::fixed(t.runs ? static_cast<double>(t.held) / t.runs : 0.0, 0) << " held |";
      }
      page << "\n";
    }
  }
  const std::string missed = failures.str();
  page << "\n"
       << (missed.empty() ? std::string("Every target of every run was reached, with no violation.\n")
                          : "<details><summary>Runs that missed a target or violated a constraint</summary>\n\n" +
                                missed + "\n</details>\n");
  bench::write_text_file(out_dir + "/arrival.md", page.str());
  if (args.has("results")) bench::update_results_page(args.get("results"), "arrival", page.str());
  std::cout << page.str() << "outputs: " << out_dir << "/arrival.md, " << out_dir << "/runs.jsonl\n";
  long violations = 0;
  for (const auto& [config, t] : a6) violations += t.violations + walls[config].violations;
  return violations == 0 ? cli::kOk : cli::kSafetyViolated;
}

}  // namespace fg::fgctl
