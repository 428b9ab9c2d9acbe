#include "services/fgctl/bench_services.h"

#include "common/cli/args.h"
#include "idl/run_summary.pb.h"
#include "services/fgctl/bench_support.h"
#include "services/fgctl/process.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <unistd.h>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

namespace fg::fgctl {
namespace {

using bench::fixed;
using namespace std::chrono_literals;

constexpr double kServiceRssLimitMb = 50.0;  // the goal: each service <= 50 MB (docs/RESULTS.md)
constexpr double kAddedCycleGoalMs = 0.3;    // the goal: DDS adds <= 0.3 ms median per cycle

std::string self_path() {
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) throw std::runtime_error("cannot find fgctl's own path");
  exe[n] = '\0';
  return exe;
}

// One child fgctl (sim or run), waited for; its exit code and peak RSS.
struct ChildRun {
  int exit_code = -1;
  double peak_rss_mb = 0.0;
};

ChildRun run_child(const std::string& name, const std::vector<std::string>& argv, const std::string& log,
                   std::chrono::seconds timeout) {
  ChildProcess child(name, argv, log);
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (child.running()) {
    if (std::chrono::steady_clock::now() > give_up) {
      child.stop();
      throw std::runtime_error(name + " did not finish within " + std::to_string(timeout.count()) + " s (see " + log +
                               ")");
    }
    std::this_thread::sleep_for(20ms);
  }
  return {child.exit_code(), child.peak_rss_mb()};
}

record::RunSummary read_summary(const std::string& path) {
  record::RunSummary summary;
  if (!google::protobuf::util::JsonStringToMessage(bench::read_text_file(path), &summary).ok())
    throw std::runtime_error("cannot read the run summary " + path);
  return summary;
}

// resources.json of `fgctl run`: {"service": {"peak_rss_mb": x, "exit_code": c, and of a completed
// run "flight_cpu_ms_per_step": y, "flight_context_switches_per_step": z}, ..., "fgctl": {flight
// fields only}}.
struct Resources {
  std::vector<std::pair<std::string, double>> rss;  // peak RSS [MB] of each service
  std::map<std::string, CpuUsePerStep> flight;      // of each process (fgctl: the recorder and the mission)
};
Resources read_resources(const std::string& path) {
  google::protobuf::Struct resources;
  if (!google::protobuf::util::JsonStringToMessage(bench::read_text_file(path), &resources).ok())
    throw std::runtime_error("cannot read " + path);
  Resources r;
  for (const auto& [process, entry] : resources.fields()) {
    const auto& fields = entry.struct_value().fields();
    if (const auto rss = fields.find("peak_rss_mb"); rss != fields.end())
      r.rss.emplace_back(process, rss->second.number_value());
    const auto cpu = fields.find("flight_cpu_ms_per_step"), switches = fields.find("flight_context_switches_per_step");
    if (cpu != fields.end() && switches != fields.end())
      r.flight[process] = {cpu->second.number_value(), switches->second.number_value()};
  }
  std::sort(r.rss.begin(), r.rss.end());
  return r;
}

// A lockstep run again with one setting of fgctl run changed, for what that setting takes off the
// cycle; none: fgctl run as shipped.
struct Variant {
  std::string label;  // after the vendor in the table
  std::string dir_suffix;
  std::vector<std::string> flags;  // added to fgctl run's
};
const Variant kAsShipped{};
const Variant kRecorderNormal{", recorder in the normal class", "-recorder-normal", {"--recorder-sched", "normal"}};
const Variant kLoopFifo{", loop in SCHED_FIFO", "-loop-fifo", {"--loop-priority", "20"}};
const Variant kInsecure{", --insecure", "-insecure", {"--insecure"}};

// The vendor's own four hops, the floor under the cycle: two request -> reply round trips through
// the vendor's API alone with listener delivery (build/bench/cyclone_pingpong, fastdds_pingpong:
// our messages and QoS, taken and answered on the delivering thread as the services do), back to
// back and at 1 kHz, between which a lockstep run's hops lie. Empty when the tools are not built.
struct VendorFloor {
  std::vector<double> back_to_back_ms, paced_ms;  // one per round
};

std::optional<double> own_round_trip_us(const std::string& tool, int domain, int rate_hz, const std::string& log) {
  ChildProcess pong("pong", {tool, "pong", std::to_string(domain), "60", "listener"}, log + ".pong");
  const ChildRun ping =
      run_child("ping", {tool, "ping", std::to_string(domain), std::to_string(rate_hz), "2000", "listener"}, log, 60s);
  pong.stop();
  if (ping.exit_code != 0) return std::nullopt;
  const std::string text = bench::read_text_file(log);
  const auto at = text.find("p50_us=");
  if (at == std::string::npos) return std::nullopt;
  return std::stod(text.substr(at + 7));
}

void measure_floor(const std::string& fgctl, const std::string& vendor, int domain, const std::string& log,
                   VendorFloor* floor) {
  const std::filesystem::path tool = std::filesystem::path(fgctl).parent_path().parent_path() / "bench" /
                                     (vendor == "cyclonedds" ? "cyclone_pingpong" : "fastdds_pingpong");
  if (!std::filesystem::exists(tool)) return;
  if (const auto b2b = own_round_trip_us(tool.string(), domain, 0, log + "-back-to-back.log"))
    floor->back_to_back_ms.push_back(2 * *b2b / 1000);
  if (const auto paced = own_round_trip_us(tool.string(), domain, 1000, log + "-1kHz.log"))
    floor->paced_ms.push_back(2 * *paced / 1000);
}

struct DdsRun {
  std::string vendor, mode;
  Variant variant;
  bool is_variant() const { return !variant.flags.empty(); }
  record::RunSummary summary;
  Resources resources;  // of its processes
  int exit_code = -1;
};

// Where each vendor's cycle spends the machine's two cores: every process's CPU time and context
// switches per step during the flight, of each vendor's lockstep run (variants left out); empty
// when no run measured them.
std::string cpu_table(const std::vector<DdsRun>& runs) {
  std::vector<const DdsRun*> lockstep_runs;
  for (const auto& r : runs)
    if (!r.is_variant() && r.mode == "lockstep" && !r.resources.flight.empty()) lockstep_runs.push_back(&r);
  if (lockstep_runs.empty()) return {};
  std::ostringstream cpu;
  cpu << "| process, during the flight |";
  for (const DdsRun* r : lockstep_runs) cpu << " " << r->vendor << ": CPU per step [ms] | context switches per step |";
  cpu << "\n|---|";
  for (std::size_t i = 0; i < lockstep_runs.size(); ++i) cpu << "---|---|";
  cpu << "\n";
  std::set<std::string> processes;
  for (const DdsRun* r : lockstep_runs)
    for (const auto& [process, use] : r->resources.flight) processes.insert(process);
  std::vector<CpuUsePerStep> totals(lockstep_runs.size());
  for (const auto& process : processes) {
    cpu << "| " << (process == "fgctl" ? "fgctl (the recorder, the mission)" : process) << " |";
    for (std::size_t i = 0; i < lockstep_runs.size(); ++i) {
      const auto use = lockstep_runs[i]->resources.flight.find(process);
      if (use == lockstep_runs[i]->resources.flight.end()) {
        cpu << " – | – |";
        continue;
      }
      totals[i].cpu_ms += use->second.cpu_ms;
      totals[i].context_switches += use->second.context_switches;
      cpu << " " << fixed(use->second.cpu_ms, 3) << " | " << fixed(use->second.context_switches, 1) << " |";
    }
    cpu << "\n";
  }
  cpu << "| all of them |";
  for (const auto& t : totals) cpu << " " << fixed(t.cpu_ms, 3) << " | " << fixed(t.context_switches, 1) << " |";
  cpu << "\n";
  return cpu.str();
}

// The run of median cycle p50 of `all` (not empty).
DdsRun median_cycle_run(std::vector<DdsRun> all) {
  std::sort(all.begin(), all.end(), [](const DdsRun& a, const DdsRun& b) {
    return a.summary.timing_ms().cycle().p50() < b.summary.timing_ms().cycle().p50();
  });
  return all[(all.size() - 1) / 2];
}

double largest_rss_mb(const DdsRun& r) {
  double mb = 0.0;
  for (const auto& [service, rss] : r.resources.rss) mb = std::max(mb, rss);
  return mb;
}

// What DDS Security (fgctl run's default) costs, per vendor: the cycle p50 of its lockstep runs with
// it and with --insecure (alternated in each round: the median of the rounds), and the largest
// service's peak RSS of the median runs.
std::string security_table(const std::vector<std::string>& vendors, std::map<std::string, std::vector<DdsRun>>& secure,
                           std::map<std::string, std::vector<DdsRun>>& insecure) {
  std::ostringstream t;
  t << "| vendor | cycle p50 with DDS Security [ms] | with --insecure [ms] | security adds [ms] | ratio |"
       " largest service's peak RSS, with / without [MB] |\n|---|---|---|---|---|---|\n";
  for (const auto& v : vendors) {
    std::vector<double> with, without;
    for (const auto& r : secure[v]) with.push_back(r.summary.timing_ms().cycle().p50());
    for (const auto& r : insecure[v]) without.push_back(r.summary.timing_ms().cycle().p50());
    const double a = bench::median(with), b = bench::median(without);
    t << "| " << v << " | " << fixed(a, 3) << " | " << fixed(b, 3) << " | " << fixed(a - b, 3) << " | "
      << fixed(a / b, 2) << " | " << fixed(largest_rss_mb(median_cycle_run(secure[v])), 1) << " / "
      << fixed(largest_rss_mb(median_cycle_run(insecure[v])), 1) << " |\n";
  }
  return t.str();
}

}  // namespace

int bench_services(int argc, char** argv, int first) {
  cli::Args args(
      "fgctl bench services",
      "The four services over DDS beside the in-process loop: `fgctl sim`, then `fgctl run` in\n"
      "lockstep for each vendor, each with DDS Security (fgctl run's default) and again with\n"
      "--insecure, alternated for --repeats rounds; then the first vendor once more\n"
      "with the recorder in the normal scheduling class, not SCHED_BATCH, and once with the loop in\n"
      "SCHED_FIFO, as in real time; and once in real time, each as a child process. Reports what\n"
      "DDS adds to the control cycle (state k written -> state k+1 written in lockstep, p50,\n"
      "against the in-process step) and the peak RSS of every service and of the in-process run,\n"
      "against the goals of issues #4 (<= 0.3 ms added) and #8 (<= 50 MB per service). DDS stays\n"
      "on the built-in loopback-only configuration; run it in a private network namespace\n"
      "(scripts/results.sh does).",
      {{"scenario", "FILE", "scenario file", "deploy/scenarios/paper_fig3.textproto"},
       {"vendors", "LIST", "vendors of the lockstep runs, comma-separated", "cyclonedds,fastdds"},
       {"realtime-vendor", "NAME", "vendor of the real-time run (none: no real-time run)", "cyclonedds"},
       {"domain", "N", "DDS domain of the runs", "230"},
       {"repeats", "N",
        "fgctl sim and each vendor's lockstep run N times, alternated; each row is the run of median cycle", "3"},
       {"out", "DIR", "output folder", "out/bench-services-<time>"},
       {"results", "FILE", "rewrite the services section of this page (docs/RESULTS.md)", ""},
       {"quiet", "", "no progress on stderr", ""}});
  if (!args.parse(argc, argv, first)) return cli::kOk;
  const std::string scenario = args.get("scenario");
  if (!std::ifstream(scenario).good()) {
    std::cerr << "fgctl bench services: cannot read the scenario '" << scenario << "'\n";
    return cli::kBadInput;
  }
  std::vector<std::string> vendors;
  {
    std::stringstream list(args.get("vendors"));
    for (std::string v; std::getline(list, v, ',');) {
      if (v != "cyclonedds" && v != "fastdds")
        throw cli::UsageError("--vendors: unknown vendor '" + v + "' (known: cyclonedds, fastdds)");
      vendors.push_back(v);
    }
  }
  const std::string realtime_vendor = args.get("realtime-vendor");
  if (realtime_vendor != "none" && realtime_vendor != "cyclonedds" && realtime_vendor != "fastdds")
    throw cli::UsageError("--realtime-vendor: unknown '" + realtime_vendor + "' (known: cyclonedds, fastdds, none)");
  const int domain = args.get_int("domain");
  if (domain < 0 || domain > 232) throw cli::UsageError("--domain: must be 0..232");
  const int repeats = args.get_int("repeats");
  if (repeats < 1 || repeats > 15) throw cli::UsageError("--repeats: must be 1..15");
  const std::string out_dir = args.has("out") ? args.get("out") : "out/bench-services-" + bench::now_stamp();
  std::filesystem::create_directories(out_dir);
  const bool quiet = args.has("quiet");
  const std::string fgctl = self_path();
  const int total = repeats * (1 + 3 * static_cast<int>(vendors.size())) + (vendors.empty() ? 0 : 2) +
                    (realtime_vendor == "none" ? 0 : 1);
  int done = 0;
  auto progress = [&](const std::string& what) {
    if (!quiet) std::cerr << "bench services: [" << ++done << "/" << total << "] " << what << '\n';
  };

  // The in-process loop: the reference step, and the memory of the whole loop in one process.
  auto sim_run = [&](int repeat) {
    progress("fgctl sim (in process)");
    const std::string dir = out_dir + "/sim-" + std::to_string(repeat);
    const ChildRun sim =
        run_child("fgctl sim", {fgctl, "sim", "--scenario", scenario, "--quiet", "--out", dir}, dir + ".log", 600s);
    if (sim.exit_code != 0 && sim.exit_code != 4)
      throw std::runtime_error("fgctl sim exited with " + std::to_string(sim.exit_code) + " (see " + dir + ".log)");
    return std::make_pair(sim, read_summary(dir + "/summary.json"));
  };
  auto dds_run = [&](const std::string& vendor, const std::string& mode, const Variant& variant,
                     const std::string& tag) {
    std::string flags;
    for (const auto& f : variant.flags) flags += " " + f;
    progress("fgctl run --mode " + mode + " --dds-vendor " + vendor + flags);
    DdsRun r;
    r.vendor = vendor;
    r.mode = mode;
    r.variant = variant;
    const std::string dir = out_dir + "/run-" + mode + "-" + vendor + variant.dir_suffix + tag;
    std::vector<std::string> run_argv = {fgctl,     "run",          "--scenario", scenario,   "--mode",
                                         mode,      "--dds-vendor", vendor,       "--domain", std::to_string(domain),
                                         "--quiet", "--no-figures", "--out",      dir};
    run_argv.insert(run_argv.end(), variant.flags.begin(), variant.flags.end());
    const ChildRun child = run_child("fgctl run", run_argv, dir + ".log", 900s);
    r.exit_code = child.exit_code;
    if (r.exit_code != 0 && r.exit_code != 4)
      throw std::runtime_error("fgctl run (" + mode + ", " + vendor + ") exited with " + std::to_string(r.exit_code) +
                               " (see " + dir + ".log)");
    r.summary = read_summary(dir + "/summary.json");
    r.resources = read_resources(dir + "/resources.json");
    return r;
  };
  // The machine's speed drifts from minute to minute: the in-process loop and each vendor's
  // lockstep run alternate, `repeats` rounds; a vendor's row is its run of median cycle p50, and
  // the in-process step the median of the sims'.
  std::optional<ChildRun> sim;  // the first round's: the memory of the in-process loop
  std::vector<double> sim_steps_p50;
  bool violated = false;
  std::map<std::string, std::vector<DdsRun>> by_vendor, insecure_by_vendor;
  std::map<std::string, VendorFloor> floors;
  std::vector<DdsRun> runs;
  try {
    for (int repeat = 0; repeat < repeats; ++repeat) {
      const auto [child, summary] = sim_run(repeat);
      if (!sim) sim = child;
      sim_steps_p50.push_back(summary.timing_ms().total().p50());
      violated = violated || summary.safety().violations() > 0;
      for (const auto& v : vendors) {
        const std::string tag = repeats > 1 ? "-" + std::to_string(repeat) : "";
        by_vendor[v].push_back(dds_run(v, "lockstep", kAsShipped, tag));
        insecure_by_vendor[v].push_back(dds_run(v, "lockstep", kInsecure, tag));
        progress("the vendor's own four hops, " + v);
        measure_floor(fgctl, v, domain, out_dir + "/own-" + v + "-" + std::to_string(repeat), &floors[v]);
      }
    }
    for (const auto& v : vendors) runs.push_back(median_cycle_run(by_vendor[v]));
    for (const auto& v : vendors) runs.push_back(median_cycle_run(insecure_by_vendor[v]));
    // What the recorder's SCHED_BATCH takes off the cycle, and what the real-time SCHED_FIFO loop
    // would: the first vendor again with each.
    if (!vendors.empty()) {
      runs.push_back(dds_run(vendors.front(), "lockstep", kRecorderNormal, ""));
      runs.push_back(dds_run(vendors.front(), "lockstep", kLoopFifo, ""));
    }
    if (realtime_vendor != "none") runs.push_back(dds_run(realtime_vendor, "realtime", kAsShipped, ""));
  } catch (const std::exception& e) {
    std::cerr << "fgctl bench services: " << e.what() << '\n';
    return cli::kFailure;
  }
  const double step_p50 = bench::median(sim_steps_p50);
  // Each round's figures, for the page: the sims' step p50s and each vendor's cycle p50s.
  std::ostringstream rounds;
  rounds << "- the " << repeats
         << " alternated rounds (fgctl sim, then each vendor's lockstep run): in-process step p50";
  for (const double p50 : sim_steps_p50) rounds << " " << fixed(p50, 3);
  for (const auto& v : vendors) {
    rounds << "; " << v << " cycle p50";
    for (const auto& r : by_vendor[v]) rounds << " " << fixed(r.summary.timing_ms().cycle().p50(), 3);
  }
  rounds << " [ms]; each row below is a vendor's run of median cycle, against the median in-process step\n";

  std::ostringstream cycle;
  cycle << "| run | steps | violations | state → command p50 / p99 / max [ms] | state → command → state (the cycle)"
           " p50 / p99 [ms] | state delivery to the governor (p50 difference) [ms] | governor step p50 [ms] | its NMPC"
           " solve p50 [ms] | its NMPC request → reply overhead p50 [ms] | in-process step p50 [ms] | DDS adds to"
           " the cycle (p50) [ms] | ÷ goal 0.3 ms |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::optional<double> worst_added;  // over the lockstep runs (only they have a cycle)
  for (const auto& r : runs) {
    const auto& timing = r.summary.timing_ms();
    const auto& latency = timing.command_latency();
    cycle << "| " << r.mode << ", " << r.vendor << r.variant.label << " | " << r.summary.steps() << " | "
          << r.summary.safety().violations() << " | " << fixed(latency.p50(), 3) << " / " << fixed(latency.p99(), 3)
          << " / " << fixed(latency.max(), 3) << " | ";
    if (timing.has_cycle()) cycle << fixed(timing.cycle().p50(), 3) << " / " << fixed(timing.cycle().p99(), 3);
    else cycle << "– (the plant's timer)";
    cycle << " | " << fixed(latency.p50() - timing.total().p50(), 3) << " | " << fixed(timing.total().p50(), 3) << " | "
          << fixed(timing.nmpc().p50(), 3) << " | " << fixed(timing.transport().p50(), 3) << " | " << fixed(step_p50, 3)
          << " | ";
    if (timing.has_cycle()) {
      const double added = timing.cycle().p50() - step_p50;
      if (!r.is_variant()) worst_added = std::max(worst_added.value_or(added), added);
      cycle << fixed(added, 3) << " | " << fixed(added / kAddedCycleGoalMs, 2) << " |\n";
    } else {
      cycle << "– | – |\n";
    }
  }

  // Against the vendor's own four hops, measured in the same rounds: what the rest of the system (the
  // recorder's and perception's readers, the status topics, the conversions and checks, the plant's
  // integration, six processes on this machine's cores) adds beyond them.
  std::ostringstream beyond;
  beyond << "| vendor | DDS adds to the cycle (p50) [ms] | the vendor's own four hops, back to back / at 1 kHz"
            " (median of the rounds) [ms] | DDS adds beyond them [ms] |\n|---|---|---|---|\n";
  for (const auto& r : runs) {
    if (r.is_variant() || !r.summary.timing_ms().has_cycle()) continue;
    const double added = r.summary.timing_ms().cycle().p50() - step_p50;
    const VendorFloor& floor = floors[r.vendor];
    beyond << "| " << r.vendor << " | " << fixed(added, 3) << " | ";
    if (floor.back_to_back_ms.empty() || floor.paced_ms.empty()) {
      beyond << "– (build/bench/*_pingpong not built, or it failed: see " << out_dir << "/own-*.log) | – |\n";
      continue;
    }
    const double b2b = bench::median(floor.back_to_back_ms), paced = bench::median(floor.paced_ms);
    beyond << fixed(b2b, 3) << " / " << fixed(paced, 3) << " | " << fixed(added - paced, 3) << " to "
           << fixed(added - b2b, 3) << " |\n";
  }

  std::ostringstream memory;
  memory << "| process | peak RSS [MB] | ÷ limit 50 MB |\n|---|---|---|\n";
  memory << "| in process: `fgctl sim` (governor, NMPC and plant in one loop) | " << fixed(sim->peak_rss_mb, 1) << " | "
         << fixed(sim->peak_rss_mb / kServiceRssLimitMb, 2) << " |\n";
  double worst_rss = 0.0;
  for (const auto& r : runs)
    for (const auto& [service, mb] : r.is_variant() ? decltype(r.resources.rss){} : r.resources.rss) {
      worst_rss = std::max(worst_rss, mb);
      memory << "| " << service << " (" << r.mode << ", " << r.vendor << ") | " << fixed(mb, 1) << " | "
             << fixed(mb / kServiceRssLimitMb, 2) << " |\n";
    }

  const std::string cpu = cpu_table(runs);
  const std::string security = vendors.empty() ? std::string() : security_table(vendors, by_vendor, insecure_by_vendor);

  const bench::Machine machine = bench::this_machine();
  std::ostringstream page;
  page << "## The services over DDS: the added cycle time and the memory of each service\n\n"
       << "- command: `" << bench::command_line(argc, argv) << "` (generated " << bench::now_text() << ")\n"
       << "- machine: " << bench::describe(machine) << "; shared with other work, so times are noisy\n"
       << "- scenario: `" << scenario
       << "`; `fgctl sim`, then `fgctl run` (plant_sim, perception, governor and"
          " nmpc as separate processes on loopback DDS) per vendor in lockstep, "
       << repeats
       << " rounds; then the first"
          " vendor's once more with the recorder in the normal class and once with the loop in SCHED_FIFO, and once in"
          " real time\n"
       << rounds.str()
       << "- state → command: from the plant state's source time to the command's (both written by their"
          " services on one clock): the governor's whole step over DDS, three hops (state, NMPC request, NMPC"
          " answer). The cycle: from state k's source time to state k + 1's, in lockstep, where the plant steps"
          " once command k has come, on the DDS thread that delivers it: four hops, and the plant's integration (20 "
          "RK4 substeps, counted against DDS"
          " here). DDS adds = the cycle's p50 − the in-process step p50 (`fgctl sim`: governor and NMPC in one"
          " loop). The vendor's own four hops: two round trips of the same request and answer through the vendor's"
          " API alone (build/bench/cyclone_pingpong, fastdds_pingpong; our messages and QoS, each side taking and"
          " answering on the delivering thread as the services do), back to back and at 1 kHz, between which a"
          " lockstep run's hops lie, measured after each vendor's run of every round (more in the DDS section below)\n"
       << "- where it goes (from fg/governor/status of every step): the governor step runs from taking the state to"
          " writing the command; within it, the NMPC solve is the nmpc service's own solver time and the request →"
          " reply overhead is the governor's wait minus that (two DDS hops, the request's and the answer's"
          " conversion and checks); state delivery is the state → command p50 minus the governor step p50\n"
       << "- the recorder (`fgctl run`'s own DDS readers of every topic) runs in SCHED_BATCH, the services in the"
          " class fgctl was started with (in real time, plant_sim and the governor in SCHED_FIFO at 20, as"
          " `fgctl run --mode realtime` starts them): its wake-ups on every sample never preempt a service of the "
          "loop, and it keeps the same"
          " share of the CPU. The rows \"recorder in the normal class\" and \"loop in SCHED_FIFO\" are the first"
          " vendor's lockstep run again, right after it, with `--recorder-sched normal` and with `--loop-priority 20`"
          " (plant_sim and the governor in SCHED_FIFO, as in real time), for what each setting takes off the cycle"
          " (one run each, not alternated; not counted against the goal)\n"
       << "- memory: each process's peak RSS from the kernel at its exit (wait4's ru_maxrss), of the runs in the"
          " table (the in-process loop: its first round); the two variant runs are left out (the same processes"
          " again)\n"
       << "- CPU: each process's time on a CPU and its context switches (voluntary or not), summed over its"
          " threads from /proc/PID/task/*/schedstat and status, between the first recorded step and the last,"
          " per step, of each vendor's lockstep run in the first table; a cycle that takes more of the two"
          " cores waits more for them; what Fast DDS's extra is made of (its syscalls, its timers per sample),"
          " taken apart with builds that were not kept: deploy/dds/README.md\n"
       << "- DDS Security: every run is secure (fgctl run's default: authentication, access control,"
          " discovery and data encrypted; docs/SECURITY.md) but the `--insecure` rows, each the vendor's lockstep"
          " run again right after its secure one in every round (the rows are each one's run of median cycle);"
          " the security table compares the medians of the rounds\n\n"
       << cycle.str() << "\n"
       << beyond.str() << "\n"
       << (security.empty() ? "" : security + "\n") << (cpu.empty() ? "" : cpu + "\n") << memory.str() << "\n"
       << "| goal | ours | limit | verdict |\n|---|---|---|---|\n"
       << "| DDS adds to the state → command → state cycle, lockstep p50, worst vendor | "
       << (worst_added ? fixed(*worst_added, 3) + " ms" : "–") << " | ≤ " << kAddedCycleGoalMs << " ms | "
       << (!worst_added                        ? "NOT MEASURED (no lockstep run)"
           : *worst_added <= kAddedCycleGoalMs ? "PASS"
                                               : "MISSED by " + fixed(*worst_added - kAddedCycleGoalMs, 3) + " ms")
       << " |\n"
       << "| peak RSS, largest service | " << fixed(worst_rss, 1) << " MB | ≤ " << kServiceRssLimitMb << " MB | "
       << (worst_rss <= kServiceRssLimitMb ? "PASS" : "MISSED") << " |\n";
  bench::write_text_file(out_dir + "/services.md", page.str());
  if (args.has("results")) bench::update_results_page(args.get("results"), "services", page.str());
  std::cout << cycle.str() << "\n"
            << beyond.str() << "\n"
            << (security.empty() ? "" : security + "\n") << (cpu.empty() ? "" : cpu + "\n") << memory.str()
            << "\noutputs: " << out_dir << "/services.md"
            << (args.has("results") ? ", " + args.get("results") : std::string()) << "\n";
  for (const auto& r : runs) violated = violated || r.summary.safety().violations() > 0;
  return violated ? cli::kSafetyViolated : cli::kOk;
}

}  // namespace fg::fgctl
