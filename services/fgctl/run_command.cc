#include "services/fgctl/run_command.h"

#include "common/cli/args.h"
#include "common/config/scenario.h"
#include "common/dds/keystore.h"
#include "common/dds/participant.h"
#include "common/record/topic_record.h"
#include "services/common/controllers.h"
#include "services/common/mission.h"
#include "services/common/run_assembly.h"
#include "services/common/runtime.h"
#include "services/fgctl/domain_claim.h"
#include "services/fgctl/fault_plan.h"
#include "services/fgctl/process.h"
#include "services/fgctl/run_outputs_writer.h"
#include "services/fgctl/run_writers.h"
#include "services/fgctl/supervisor.h"
#include "services/fgctl/topic_tap.h"

#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>

namespace fg::fgctl {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// How long discovery is given on a domain before it is judged free: ten times what the claim's
// Cyclone DDS participant took at most here to find one of either vendor (docs/FAULTS.md).
constexpr std::chrono::milliseconds kDomainSettle{1000};

// A run's id: 64 random bits, never 0 (0 is "no run").
std::uint64_t new_run_id() {
  std::random_device device;
  for (;;) {
    const std::uint64_t id = static_cast<std::uint64_t>(device()) << 32 | device();
    if (id != 0) return id;
  }
}

std::string executable_dir() {
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) throw std::runtime_error("cannot find fgctl's own path");
  exe[n] = '\0';
  return std::filesystem::path(exe).parent_path().string();
}

std::string stamp() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", std::localtime(&now));
  return text;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

dds::Vendor vendor_option(const cli::Args& args, const std::string& name, dds::Vendor fallback) {
  if (!args.has(name)) return fallback;
  const auto v = dds::parse_vendor(args.get(name));
  if (!v) throw cli::UsageError("--" + name + ": unknown vendor '" + args.get(name) + "' (known: cyclonedds, fastdds)");
  return *v;
}

// Each process's CPU during the flight: read from /proc when the first step is recorded and when
// the last one is, over the steps between. A service restarted in between (a new pid) is left out.
class FlightCpu {
 public:
  bool begun() const { return from_step_ >= 0; }
  bool ended() const { return to_step_ >= 0; }
  void begin(std::int64_t step, const std::vector<std::unique_ptr<ChildProcess>>& children) {
    from_step_ = step;
    at_begin_ = read_all(children);
  }
  void end(std::int64_t step, const std::vector<std::unique_ptr<ChildProcess>>& children) {
    to_step_ = step;
    at_end_ = read_all(children);
  }
  // Of the process `name` (a service, or "fgctl": the recorder and the mission).
  std::optional<CpuUsePerStep> per_step(const std::string& name) const {
    const auto a = at_begin_.find(name), b = at_end_.find(name);
    if (!ended() || to_step_ <= from_step_ || a == at_begin_.end() || b == at_end_.end() ||
        a->second.pid != b->second.pid)
      return std::nullopt;
    const double steps = static_cast<double>(to_step_ - from_step_);
    return CpuUsePerStep{1e-6 * static_cast<double>(b->second.use.on_cpu_ns - a->second.use.on_cpu_ns) / steps,
                         static_cast<double>(b->second.use.context_switches - a->second.use.context_switches) / steps};
  }
  std::int64_t steps() const { return ended() ? to_step_ - from_step_ : 0; }

 private:
  struct Reading {
    pid_t pid = -1;
    CpuUse use;
  };
  static std::map<std::string, Reading> read_all(const std::vector<std::unique_ptr<ChildProcess>>& children) {
    std::map<std::string, Reading> readings;
    for (const auto& child : children)
      if (child->running())
        if (const auto use = read_cpu_use(child->pid())) readings[child->name()] = {child->pid(), *use};
    if (const auto use = read_cpu_use(getpid())) readings["fgctl"] = {getpid(), *use};
    return readings;
  }
  std::int64_t from_step_ = -1, to_step_ = -1;
  std::map<std::string, Reading> at_begin_, at_end_;
};

// resources.json: each service's peak resident set (the kernel's, at its exit) and, of a completed
// run, the CPU time and context switches per step of each process during the flight (fgctl's own
// too: the recorder and the mission).
void write_resources(const std::vector<std::unique_ptr<ChildProcess>>& children, const FlightCpu& flight,
                     const std::string& path, bool quiet) {
  std::ofstream out(path);
  out << "{";
  std::string line;
  auto flight_fields = [&](const std::string& name) {
    const auto per_step = flight.per_step(name);
    if (!per_step) return std::string();
    char fields[160];
    std::snprintf(
        fields, sizeof fields,
        "\"flight_steps\": %lld, \"flight_cpu_ms_per_step\": %.4f, \"flight_context_switches_per_step\": %.2f",
        static_cast<long long>(flight.steps()), per_step->cpu_ms, per_step->context_switches);
    return std::string(fields);
  };
  for (std::size_t i = 0; i < children.size(); ++i) {
    char entry[160];
    std::snprintf(entry, sizeof entry, "%s\n  \"%s\": {\"peak_rss_mb\": %.1f, \"exit_code\": %d", i ? "," : "",
                  children[i]->name().c_str(), children[i]->peak_rss_mb(), children[i]->exit_code());
    const std::string fields = flight_fields(children[i]->name());
    out << entry << (fields.empty() ? "" : ", ") << fields << "}";
    char brief[80];
    std::snprintf(brief, sizeof brief, " %s %.1f", children[i]->name().c_str(), children[i]->peak_rss_mb());
    line += brief;
  }
  if (const std::string fields = flight_fields("fgctl"); !fields.empty())
    out << (children.empty() ? "" : ",") << "\n  \"fgctl\": {" << fields << "}";
  out << "\n}\n";
  if (!out) std::fprintf(stderr, "run: cannot write %s\n", path.c_str());
  if (!quiet) std::fprintf(stderr, "run: peak RSS [MB]%s\n", line.c_str());
}

// The services of one run, their vendors and command lines.
struct ServicePlan {
  std::string name;
  std::string binary;
  dds::Vendor vendor;
  std::vector<std::string> extra;
};

// The values of every `--fault SPEC` (the option may be repeated), taken out of argv.
std::vector<std::string> take_fault_options(int argc, char** argv, int first, std::vector<char*>* rest) {
  std::vector<std::string> faults;
  rest->assign(argv, argv + std::min(first, argc));
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--fault" && i + 1 < argc) faults.push_back(argv[++i]);
    else if (a.rfind("--fault=", 0) == 0) faults.push_back(a.substr(8));
    else if (a == "--fault") throw cli::UsageError("--fault: missing its value (see --help)");
    else rest->push_back(argv[i]);
  }
  rest->push_back(nullptr);
  return faults;
}

// Appends `--NAME value` to `extra` when the option was given.
void forward(const cli::Args& args, const std::string& name, std::vector<std::string>* extra) {
  if (!args.has(name)) return;
  extra->push_back("--" + name);
  extra->push_back(args.get(name));
}

// --recorder-sched of fgctl run and fgctl record: true for batch; a usage error names a bad value.
bool recorder_in_batch_class(const cli::Args& args, const std::string& command) {
  const std::string value = args.get("recorder-sched");
  if (value != "batch" && value != "normal")
    throw cli::UsageError(command + ": --recorder-sched must be batch or normal, not '" + value + "'");
  return value == "batch";
}

// Before the recorder's participant exists, so that its DDS threads inherit the class.
void enter_recorder_class(bool batch, const char* progress_prefix, bool quiet) {
  if (batch && !enter_batch_scheduling() && !quiet)
    std::fprintf(stderr, "%s: the recorder stays in the normal scheduling class (SCHED_BATCH refused: %s)\n",
                 progress_prefix, std::strerror(errno));
}

}  // namespace

int run_command(int argc, char** argv, int first) {
  cli::Args args(
      "fgctl run",
      "Flies a scenario with the four services as separate processes over DDS on loopback\n"
      "(plant_sim, perception, governor, nmpc), publishes the mission's targets at their times,\n"
      "records every topic, stops the services at the end (and on Ctrl-C), and writes the run\n"
      "outputs (summary.json, trajectory.csv, record.fgrec, logs/, figures/).",
      {{"scenario", "FILE", "scenario file (protobuf text format)", ""},
       {"controller", "NAME", "fg-nmpc | nmpc | erg-psc", "fg-nmpc"},
       {"horizon", "N", "NMPC horizon N (default: the scenario's)", ""},
       {"mode", "MODE", "lockstep | realtime", "lockstep"},
       {"out", "DIR", "output folder", "out/run-<scenario>-<controller>-<time>"},
       {"domain", "ID",
        "DDS domain id (default: the first of 0..232 where discovery finds no other participant; said on stderr and in "
        "summary.json); a given one that is in use is refused unless --join",
        ""},
       {"join", "",
        "with --domain: fly there even when another system is on it (its samples, of another run id, are left out)",
        ""},
       {"vehicle", "ID", "the vehicle's id (the key of every topic, passed to every service)",
        services::kDefaultVehicleId},
       {"dds-vendor", "NAME", "vendor of every service and of fgctl ($FG_DDS_VENDOR, else cyclonedds)", ""},
       {"plant-vendor", "NAME", "vendor of plant_sim (default: --dds-vendor)", ""},
       {"perception-vendor", "NAME", "vendor of perception", ""},
       {"governor-vendor", "NAME", "vendor of governor", ""},
       {"nmpc-vendor", "NAME", "vendor of nmpc", ""},
       {"dds-config", "FILE", "vendor XML config for every process (default: built-in loopback)", ""},
       {"keystore", "DIR",
        "DDS Security (on unless --insecure): every service and fgctl take their identity of keystore DIR, made there "
        "with every identity when missing (fgctl security); default: $FG_KEYSTORE, else ~/.cache/fgnmpc/keystore "
        "($XDG_CACHE_HOME), else OUT/keystore",
        ""},
       {"insecure", "",
        "no DDS Security: any participant on the domain may write the system's topics (for comparison, for tools "
        "without credentials, and for mixed vendors, which Debian's Cyclone DDS and Fast DDS cannot run securely "
        "together)",
        ""},
       {"nmpc-deadline-ms", "MS",
        "NMPC deadline per step (default: 5000 lockstep, 0.3 Ts real time: 15 ms for Ts = 50 ms)", ""},
       {"sensing-radius", "M", "perception's sensing radius (default: the scenario's; 0 = all)", ""},
       {"duration", "S", "fly this long (default: the scenario's duration)", ""},
       {"timeout-s", "S", "give up after this much wall-clock time (default: 120 + 10 x duration)", ""},
       {"no-figures", "", "do not draw the report's figures", ""},
       {"json", "", "print summary.json to stdout instead of the table", ""},
       {"quiet", "", "no progress on stderr", ""},
       {"log-level", "LEVEL", "the services' log level", "info"},
       {"recorder-sched", "CLASS",
        "scheduling class of fgctl's own threads (the recorder, the mission): batch, whose wake-ups never preempt a "
        "service, or normal",
        "batch"},
       {"loop-priority", "P",
        "SCHED_FIFO priority of the control loop, plant_sim and the governor both (nmpc and perception keep fgctl's "
        "class); 0: none (default: 20 real time, 0 lockstep)",
        ""},
       {"restart", "POLICY",
        "a service other than the plant that exits unasked: on-failure (started again, with a backoff, at most 5 "
        "times) or no (the run ends)",
        "on-failure"},
       {"nmpc-replicas", "K", "run K nmpc services (nmpc, nmpc2, ...); the governor takes the first valid answer", "1"},
       {"degraded-mode", "on|off", "fg-nmpc: ERG+PSC while the NMPC does not answer (governor's default: on)", ""},
       {"command-timeout-ms", "MS", "plant failsafe after this long without a command", ""},
       {"fault", "SPEC", "inject KIND:SERVICE@T[+D], KIND kill | freeze | restart, T simulated s (repeatable)", ""},
       {"inject-latency-ms", "A[-B]", "fault injection in the first nmpc: answers A (A..B) ms late", ""},
       {"inject-drop", "P", "fault injection in the first nmpc: drop answers with probability P", ""},
       {"inject-corrupt", "P:KIND", "fault injection in the first nmpc: corrupt answers (nan | seq | collide)", ""},
       {"inject-window", "A[-B]", "the nmpc's injected faults act in simulated time [A, B) s only", ""},
       {"inject-seed", "N", "seed of the nmpc's injected faults", ""},
       {"late-map", "S", "fault injection in perception: every map version S s late", ""}});
  std::vector<char*> rest;
  const std::vector<std::string> fault_texts = take_fault_options(argc, argv, first, &rest);
  if (!args.parse(static_cast<int>(rest.size()) - 1, rest.data(), first)) return cli::kOk;
  if (!args.has("scenario")) throw cli::UsageError("fgctl run: --scenario FILE is required (see --help)");
  RunDescription d;
  d.controller = args.get("controller");
  const services::ControllerKind controller = services::controller_option(d.controller, "fgctl run");
  d.mode = args.get("mode");
  if (d.mode != "lockstep" && d.mode != "realtime")
    throw cli::UsageError("fgctl run: unknown mode '" + d.mode + "' (known: lockstep, realtime)");
  std::optional<int> requested_domain;
  if (args.has("domain")) {
    requested_domain = args.get_int("domain");
    if (*requested_domain < 0 || *requested_domain > 232)
      throw cli::UsageError("fgctl run: --domain must be in 0..232");
    if (*requested_domain > dds::kMaxSecureDomainId && !args.has("insecure"))
      throw cli::UsageError("fgctl run: --domain " + std::to_string(*requested_domain) +
                            ": DDS Security covers domains 0.." + std::to_string(dds::kMaxSecureDomainId) +
                            " only; take one of those, or add --insecure");
  }
  if (args.has("insecure") && args.has("keystore"))
    throw cli::UsageError("fgctl run: --insecure and --keystore: choose one");
  if (args.has("join") && !requested_domain)
    throw cli::UsageError("fgctl run: --join needs --domain (the domain to join)");
  const std::string vehicle = args.get("vehicle");
  if (vehicle.empty() || static_cast<int>(vehicle.size()) > dds::bounds::kMaxVehicleId)
    throw cli::UsageError("fgctl run: --vehicle must be 1.." + std::to_string(dds::bounds::kMaxVehicleId) +
                          " characters");
  const dds::Vendor base_vendor = dds::resolve_vendor(args.has("dds-vendor") ? args.get("dds-vendor") : "");

  config::LoadedScenario scenario;
  try {
    scenario = config::load_scenario_file(args.get("scenario"));
  } catch (const config::ScenarioError& e) {
    std::cerr << "fgctl run: " << e.what() << '\n';
    return cli::kBadInput;
  }
  d.horizon = args.has("horizon") ? args.get_int("horizon") : scenario.nmpc.horizon;
  if (d.horizon < 1 || d.horizon > dds::bounds::kMaxHorizon)
    throw cli::UsageError("fgctl run: --horizon must be in 1.." + std::to_string(dds::bounds::kMaxHorizon));
  const double ts = scenario.governor.sample_time;
  if (args.has("duration")) {
    scenario.duration = args.get_double("duration");
    if (!(scenario.duration > 0.0)) throw cli::UsageError("fgctl run: --duration must be > 0");
  }
  const auto steps = static_cast<std::int64_t>(std::floor(scenario.duration / ts + 1e-9));
  const double timeout_s = args.has("timeout-s") ? args.get_double("timeout-s") : 120.0 + 10.0 * scenario.duration;
  const std::string out_dir =
      args.has("out") ? args.get("out") : "out/run-" + scenario.name + "-" + d.controller + "-" + stamp();
  const bool quiet = args.has("quiet");
  const bool recorder_batch = recorder_in_batch_class(args, "fgctl run");
  std::filesystem::create_directories(out_dir + "/logs");

  // Real time: the NMPC gets 0.3 Ts per step, so a command follows the previous one within Ts + 0.3 Ts
  // plus the plant's and the scheduler's jitter, inside the fault suite's bound of 1.5 Ts.
  constexpr double kRealTimeDeadlineFraction = 0.3;
  std::vector<ServicePlan> plan = {
      {"plant_sim",
       "fg_plant_sim",
       vendor_option(args, "plant-vendor", base_vendor),
       {"--mode", d.mode, "--steps", std::to_string(steps), "--wait-for-readers", "3"}},
      {"perception", "fg_perception", vendor_option(args, "perception-vendor", base_vendor), {}},
      {"governor",
       "fg_governor",
       vendor_option(args, "governor-vendor", base_vendor),
       {"--controller", d.controller, "--horizon", std::to_string(d.horizon), "--nmpc-deadline-ms",
        args.has("nmpc-deadline-ms") ? args.get("nmpc-deadline-ms")
        : d.mode == "lockstep"       ? "5000"
                                     : std::to_string(kRealTimeDeadlineFraction * ts * 1e3)}},
      {"nmpc", "fg_nmpc", vendor_option(args, "nmpc-vendor", base_vendor), {}}};
  if (args.has("sensing-radius")) {
    plan[1].extra.push_back("--sensing-radius");
    plan[1].extra.push_back(args.get("sensing-radius"));
  }
  forward(args, "command-timeout-ms", &plan[0].extra);
  forward(args, "late-map", &plan[1].extra);
  forward(args, "degraded-mode", &plan[2].extra);
  if (args.has("inject-window") && !args.has("inject-latency-ms") && !args.has("inject-drop") &&
      !args.has("inject-corrupt"))
    throw cli::UsageError(
        "fgctl run: --inject-window bounds --inject-latency-ms, --inject-drop or --inject-corrupt; none is given");
  // Real time: the plant's clock and the governor's step ahead of whatever else the machine runs, so
  // that the command gap is the system's and not a queue for the CPU; the NMPC, whose lateness is
  // the governor's to handle (Algorithm 1, lines 30-40), and perception keep fgctl's class. Both at
  // one priority: a plant thread above the governor would preempt it on every command it wrote,
  // and the governor, pushed to the other CPU, would wait there (28-33 ms measured) while that CPU
  // stayed idle (docs/FAULTS.md).
  const int loop_priority = args.has("loop-priority") ? args.get_int("loop-priority") : d.mode == "realtime" ? 20 : 0;
  if (loop_priority < 0 || loop_priority > 98) throw cli::UsageError("fgctl run: --loop-priority must be in 0..98");
  if (loop_priority > 0) {
    plan[0].extra.insert(plan[0].extra.end(), {"--rt-priority", std::to_string(loop_priority)});
    plan[2].extra.insert(plan[2].extra.end(), {"--rt-priority", std::to_string(loop_priority)});
  }
  for (const char* name : {"inject-latency-ms", "inject-drop", "inject-corrupt", "inject-window", "inject-seed"})
    forward(args, name, &plan[3].extra);
  const std::string restart = args.get("restart");
  if (restart != "on-failure" && restart != "no")
    throw cli::UsageError("fgctl run: --restart: '" + restart + "' (known: on-failure, no)");
  RestartPolicy restart_policy;
  restart_policy.on_failure = restart == "on-failure";
  const int replicas = args.get_int("nmpc-replicas");
  if (replicas < 1 || replicas > 8) throw cli::UsageError("fgctl run: --nmpc-replicas must be in 1..8");
  for (int i = 2; i <= replicas; ++i) plan.push_back({"nmpc" + std::to_string(i), "fg_nmpc", plan[3].vendor, {}});
  if (!services::uses_nmpc(controller)) plan.erase(plan.begin() + 3, plan.end());  // the nmpc and its replicas
  std::vector<std::string> service_names;
  for (const auto& s : plan) service_names.push_back(s.name);
  // DDS Security, unless --insecure: each service takes the identity of its binary (fg_nmpc: nmpc,
  // its replicas too).
  const bool secure = !args.has("insecure");
  std::string keystore;
  if (secure) {
    for (const auto& s : plan)
      if (s.vendor != base_vendor)
        throw cli::UsageError(
            "fgctl run: DDS Security needs every service on one vendor: Debian's Cyclone DDS and Fast DDS "
            "fail each other's secure handshake (docs/SECURITY.md); add --insecure to fly mixed vendors without it");
    keystore = args.has("keystore") ? args.get("keystore") : dds::default_keystore_dir();
    if (keystore.empty()) keystore = out_dir + "/keystore";
    dds::create_system_keystore(keystore);
    for (auto& s : plan) s.extra.insert(s.extra.end(), {"--keystore", keystore, "--identity", s.binary.substr(3)});
  } else {
    for (auto& s : plan) s.extra.push_back("--insecure");
  }
  const std::vector<FaultSpec> faults = parse_fault_specs(fault_texts, service_names);
  // fgctl's own participant: the recorder and the mission, and the run's claim of its domain.
  dds::ParticipantConfig pc;
  pc.vendor = base_vendor;
  pc.config_file = args.get("dds-config");
  pc.name = "fgctl";
  pc.run_id = new_run_id();
  pc.domain_claim_ns = system_now_ns();
  if (secure) pc.security = dds::identity_files(keystore, "fgctl");
  d.dds_security = secure ? "on" : "off (--insecure)";
  d.run_id = dds::run_id_text(pc.run_id);
  d.vehicle_id = vehicle;
  // fgctl's own threads (the recorder's DDS readers above all, the mission and the fault injector)
  // in SCHED_BATCH; the services start in the class fgctl had. What it takes off the lockstep cycle
  // is in docs/RESULTS.md (fgctl bench services runs both).
  enter_recorder_class(recorder_batch, "run", quiet);
  DomainChoice claim;
  try {
    claim = claim_domain(pc, requested_domain, args.has("join"), 0, kDomainSettle);
  } catch (const DomainTakenError& e) {
    std::cerr << "fgctl run: " << e.what() << '\n';
    return cli::kDomainTaken;
  }
  const int domain = claim.participant->domain_id();
  // The recorder's and the mission's participant: the claim itself when it is of fgctl's vendor.
  std::unique_ptr<dds::Participant> own;
  if (base_vendor != claim.participant->vendor()) {
    dds::ParticipantConfig recorder_config = pc;
    recorder_config.domain_id = domain;
    recorder_config.domain_claim_ns = 0;
    own = dds::Participant::create(recorder_config);
  }
  dds::Participant* participant = own ? own.get() : claim.participant.get();
  d.domain_id = domain;
  if (!quiet) {
    for (const auto& passed : claim.passed_over) std::fprintf(stderr, "run: passed over %s\n", passed.c_str());
    for (const auto& other : claim.joined)
      std::fprintf(stderr, "run: --join: domain %d already holds %s\n", domain, other.c_str());
    std::fprintf(stderr, "run: domain %d, run %s, vehicle %s\n", domain, d.run_id.c_str(), vehicle.c_str());
  }
  TopicTap tap(*participant, vehicle);
  RunWriters writers(pc.run_id, {participant->guid_prefix(), claim.participant->guid_prefix()});
  std::set<int> run_pids = {static_cast<int>(getpid())};
  // When to ask discovery again who is on the domain: for a writer not known yet, and every 500 ms.
  auto learn_unknown_at = Clock::now(), learn_all_at = Clock::now();
  auto target_writer = participant->writer<dds::TargetReference>(dds::topics::kTarget, dds::QosProfile::kLatched,
                                                                 services::target_qos_options());

  record::RecordHeader header;
  header.set_format_version(record::kRecordFormatVersion);
  header.set_created_unix_ns(system_now_ns());
  header.set_scenario_path(scenario.path);
  header.set_scenario_text(read_file(scenario.path));
  header.set_controller(d.controller);
  header.set_horizon(d.horizon);
  header.set_mode(d.mode);
  header.set_domain_id(domain);
  header.set_run_id(d.run_id);
  header.set_vehicle_id(vehicle);
  header.set_dds_security(d.dds_security);
  for (const auto& s : plan) (*header.mutable_vendors())[s.name] = dds::vendor_name(s.vendor);
  d.vendor = vendor_label(header);
  (*header.mutable_vendors())["fgctl"] = dds::vendor_name(base_vendor);
  record::RecordWriter recorder(out_dir + "/record.fgrec", header);
  services::RunAssembler run;
  run.expect(ts, steps);
  const auto sink = [&](const record::Sample& sample) {
    recorder.append(sample);
    run.add(sample);
    if (writers.count(sample.topic(), sample.writer()) && Clock::now() >= learn_unknown_at) {
      writers.learn(participant->discovered_participants(0ns), run_pids);
      learn_unknown_at = Clock::now() + 20ms;
    }
  };

  // The mission. Each target carries the time it applies from (requested_at_s); the governor uses
  // the latest whose time has come. In lockstep the whole mission goes out before anything starts
  // (latched, 16 deep, so the late-joining governor gets all of it) and every step sees its target
  // exactly as in `fgctl sim`; in real time each target is published when its time comes.
  services::MissionPublisher mission(services::mission_targets(scenario, vehicle), *target_writer);
  const bool lockstep = d.mode == "lockstep";
  mission.publish_until(lockstep ? std::numeric_limits<double>::infinity() : 0.0);

  services::install_stop_handlers();
  const std::string bin = executable_dir();
  std::vector<std::unique_ptr<ChildProcess>> children;
  std::vector<int> starts(plan.size(), 0);
  auto start = [&](std::size_t i) {
    const ServicePlan& s = plan[i];
    std::vector<std::string> argv_child = {bin + "/" + s.binary,
                                           "--scenario",
                                           scenario.path,
                                           "--domain",
                                           std::to_string(domain),
                                           "--dds-vendor",
                                           dds::vendor_name(s.vendor),
                                           "--log-level",
                                           args.get("log-level"),
                                           "--vehicle",
                                           vehicle,
                                           "--run-id",
                                           d.run_id};
    if (args.has("dds-config")) {
      argv_child.push_back("--dds-config");
      argv_child.push_back(args.get("dds-config"));
    }
    argv_child.insert(argv_child.end(), s.extra.begin(), s.extra.end());
    const std::string log =
        out_dir + "/logs/" + s.name + (starts[i] > 0 ? "." + std::to_string(starts[i]) : "") + ".log";
    ++starts[i];
    auto child = std::make_unique<ChildProcess>(s.name, argv_child, log);
    run_pids.insert(child->pid());
    return child;
  };
  for (std::size_t i = 0; i < plan.size(); ++i) children.push_back(start(i));
  auto index_of = [&](const std::string& service) {
    return static_cast<std::size_t>(std::find(service_names.begin(), service_names.end(), service) -
                                    service_names.begin());
  };
  FaultInjector injector(
      faults,
      {[&](const std::string& service, int signal_number) { children[index_of(service)]->signal(signal_number); },
       [&](const std::string& service) {
         const std::size_t i = index_of(service);
         children[i]->stop(0ms);
         children[i] = start(i);
       }},
      quiet);
  if (!quiet)
    std::fprintf(stderr, "run: %s with %s (N = %d), %s, %s; %lld steps; outputs in %s\n", scenario.name.c_str(),
                 d.controller.c_str(), d.horizon, d.mode.c_str(), d.vendor.c_str(), static_cast<long long>(steps),
                 out_dir.c_str());

  Supervisor supervisor(restart_policy);
  const auto started = Clock::now();
  auto last_progress = started;
  std::string stopped_because;
  std::optional<Clock::time_point> plant_done_at;
  FlightCpu flight_cpu;
  while (stopped_because.empty()) {
    tap.wait_and_drain(20ms, sink);
    // A writer not known yet is looked up again every 20 ms until discovery names it, not only when
    // it writes again: a service killed just after its one sample (perception's latched map) would
    // otherwise be gone from discovery before the next look, and its sample judged foreign.
    if (writers.unresolved() && Clock::now() >= learn_unknown_at) {
      writers.learn(participant->discovered_participants(0ns), run_pids);
      learn_unknown_at = Clock::now() + 20ms;
    }
    if (Clock::now() >= learn_all_at) {
      writers.learn(participant->discovered_participants(0ns), run_pids);
      learn_all_at = Clock::now() + 500ms;
    }
    const std::int64_t k = run.contiguous_steps();
    if (k >= 1 && !flight_cpu.begun()) flight_cpu.begin(k, children);
    if (k >= steps && flight_cpu.begun() && !flight_cpu.ended()) flight_cpu.end(k, children);
    if (k >= 0) mission.publish_until(static_cast<double>(k) * ts);
    injector.advance(static_cast<double>(std::max<std::int64_t>(k, 0)) * ts);
    if (k >= steps) stopped_because = "completed";
    else if (services::stop_requested()) stopped_because = "interrupted";
    else if (std::chrono::duration<double>(Clock::now() - started).count() > timeout_s) stopped_because = "timed out";
    const double flight_s = static_cast<double>(std::max<std::int64_t>(k, 0)) * ts;
    for (auto& child : children) {
      if (!stopped_because.empty() || child->running() || injector.is_down(child->name()) ||
          supervisor.waiting(child->name()))
        continue;
      if (child->name() == "plant_sim") {  // the vehicle: its exit ends the flight
        if (child->exit_code() == 0) {
          if (!plant_done_at) plant_done_at = Clock::now();
          else if (Clock::now() - *plant_done_at > 2s) stopped_because = "the plant finished";
        } else {
          stopped_because = "plant_sim " + Supervisor::describe_exit(child->exit_code());
        }
      } else {  // the flight goes on; the service comes back unless the policy says no
        const bool again = supervisor.exited(child->name(), child->exit_code(), flight_s, Clock::now());
        std::fprintf(stderr, "run: t = %.2f s: %s %s%s\n", flight_s, child->name().c_str(),
                     Supervisor::describe_exit(child->exit_code()).c_str(),
                     again                       ? "; starting it again"
                     : restart_policy.on_failure ? "; restart limit reached"
                                                 : "");
        if (!again) stopped_because = child->name() + " " + Supervisor::describe_exit(child->exit_code());
      }
    }
    for (const std::string& service : supervisor.due(Clock::now())) {
      const std::size_t i = index_of(service);
      children[i] = start(i);
      supervisor.restarted(service, flight_s);
      if (!quiet)
        std::fprintf(stderr, "run: t = %.2f s: %s started again (pid %d)\n", flight_s, service.c_str(),
                     children[i]->pid());
    }
    if (!quiet && Clock::now() - last_progress > 1s) {
      last_progress = Clock::now();
      std::fprintf(stderr, "run: t = %6.2f s of %.2f s (step %lld/%lld), %llu samples recorded\n",
                   std::max<double>(0.0, static_cast<double>(k) * ts), scenario.duration,
                   static_cast<long long>(std::max<std::int64_t>(k, 0)), static_cast<long long>(steps),
                   static_cast<unsigned long long>(recorder.total()));
    }
  }
  // The last step's command and status, then stop everyone.
  const auto settle_until = Clock::now() + (stopped_because == "completed" ? 1000ms : 200ms);
  while (Clock::now() < settle_until && !(run.has_command(steps) && run.has_status(steps)))
    tap.wait_and_drain(10ms, sink);
  // Who wrote what was recorded, while the services are still there: Fast DDS may name a service's
  // participant to fgctl only after its first samples came (a service just restarted).
  for (const auto give_up = Clock::now() + 2s;;) {
    writers.learn(participant->discovered_participants(0ns), run_pids);
    if (!writers.unresolved() || Clock::now() > give_up) break;
    std::this_thread::sleep_for(50ms);
  }
  for (auto& child : children) {
    child->signal(SIGCONT);  // a frozen service could not handle SIGTERM
    child->stop();
  }
  tap.drain(sink);
  recorder.close();
  write_resources(children, flight_cpu, out_dir + "/resources.json", quiet);
  if (!quiet) {
    std::fprintf(stderr, "run: %s after %.1f s of wall-clock time; %llu samples in %s\n", stopped_because.c_str(),
                 std::chrono::duration<double>(Clock::now() - started).count(),
                 static_cast<unsigned long long>(recorder.total()), recorder.path().c_str());
    std::string counts;
    for (const auto& [topic, count] : recorder.counts()) counts += " " + topic + " " + std::to_string(count);
    std::fprintf(stderr, "run: recorded%s\n", counts.c_str());
    for (const auto& [topic, count] : tap.rejected())
      if (count > 0)
        std::fprintf(stderr, "run: %llu malformed samples rejected on %s\n", static_cast<unsigned long long>(count),
                     topic.c_str());
  }
  if (run.contiguous_steps() < 0) {
    std::cerr << "fgctl run: no plant state was received (" << stopped_because << "); see " << out_dir << "/logs/\n";
    return cli::kFailure;
  }
  for (const auto& f : writers.foreign()) {
    record::ForeignWriter w;
    w.set_topic(f.topic);
    w.set_writer(f.writer);
    w.set_samples(f.samples);
    d.foreign_writers.push_back(w);
    std::cerr << "fgctl run: " << f.samples << " recorded samples of " << f.topic << " were written by " << f.writer
              << ", not by this run's services: they carried the run's id, and the loop's readers took them\n";
  }
  d.other_run_samples = static_cast<std::int64_t>(tap.other_run());
  if (d.other_run_samples > 0)
    std::cerr << "fgctl run: " << d.other_run_samples << " samples of another run on domain " << domain
              << " left out\n";
  const record::RunSummary summary = write_run_outputs(run, scenario, d, out_dir, supervisor.events());
  if (run.foreign_states() > 0)
    std::cerr << "fgctl run: " << run.foreign_states()
              << " recorded plant states were not the plant's (seq or sim time "
              << "outside the run): someone else writes fg/plant/state on domain " << domain << "; left out\n";
  if (!args.has("no-figures")) write_figures(out_dir, quiet);
  print_run(summary, out_dir, args.has("json"));
  if (stopped_because != "completed") {
    std::cerr << "fgctl run: incomplete run (" << stopped_because << "): " << run.contiguous_steps() << " of " << steps
              << " steps; outputs cover what was recorded\n";
    if (run.last_state() > run.contiguous_steps() + 1)
      std::cerr << "fgctl run: the record lacks plant state " << run.contiguous_steps() + 1
                << " but holds later ones, up to " << run.last_state()
                << ": the recorder fell further behind the loop than its writers keep samples for\n";
    return services::stop_requested() ? 130 : cli::kFailure;
  }
  if (summary.safety().commands_outside_limits() > 0)
    std::cerr << "fgctl run: " << summary.safety().commands_outside_limits() << " recorded commands were outside the "
              << "actuator limits (the plant saturated them): not the governor's\n";
  if (summary.safety().violations() > 0 || summary.safety().commands_outside_limits() > 0) return cli::kSafetyViolated;
  return d.foreign_writers.empty() ? cli::kOk : cli::kForeignWriter;
}

}  // namespace fg::fgctl

namespace fg::fgctl {

int record_command(int argc, char** argv, int first) {
  cli::Args args(
      "fgctl record",
      "Joins a running system and records every fg/ topic into a record file until Ctrl-C or\n"
      "--duration. `fgctl report` rebuilds a run's outputs from it when it holds the scenario.",
      {{"out", "FILE", "record file to write", ""},
       {"scenario", "FILE", "the scenario the system runs (stored in the record for `fgctl report`)", ""},
       {"controller", "NAME", "stored in the record header", "fg-nmpc"},
       {"horizon", "N", "stored in the record header", "5"},
       {"mode", "MODE", "stored in the record header", "lockstep"},
       {"domain", "ID", "DDS domain id", "0"},
       {"dds-vendor", "NAME", "cyclonedds | fastdds ($FG_DDS_VENDOR, else cyclonedds)", ""},
       {"dds-config", "FILE", "vendor XML config (default: built-in loopback)", ""},
       {"vehicle", "ID", "vehicle id", services::kDefaultVehicleId},
       {"keystore", "DIR", "DDS Security: the keystore of a secure system (default: $FG_KEYSTORE)", ""},
       {"identity", "NAME", "the keystore's identity to take", "recorder"},
       {"insecure", "", "no DDS Security, even with $FG_KEYSTORE set", ""},
       {"duration", "S", "stop after this many seconds (default: until Ctrl-C)", ""},
       {"until-flight-ends", "",
        "stop once the record holds the scenario's last plant state and 1 s more (needs --scenario; --duration still "
        "bounds it)",
        ""},
       {"recorder-sched", "CLASS",
        "scheduling class of the recorder: batch, whose wake-ups never preempt the system it records, or normal",
        "batch"},
       {"quiet", "", "no progress on stderr", ""}});
  if (!args.parse(argc, argv, first)) return cli::kOk;
  if (!args.has("out")) throw cli::UsageError("fgctl record: --out FILE is required (see --help)");
  if (args.has("until-flight-ends") && !args.has("scenario"))
    throw cli::UsageError("fgctl record: --until-flight-ends needs --scenario FILE (whose duration ends the flight)");
  const bool recorder_batch = recorder_in_batch_class(args, "fgctl record");
  record::RecordHeader header;
  header.set_format_version(record::kRecordFormatVersion);
  header.set_created_unix_ns(system_now_ns());
  header.set_controller(args.get("controller"));
  header.set_horizon(args.get_int("horizon"));
  header.set_mode(args.get("mode"));
  std::int64_t last_step = -1;  // the scenario's last step, when --until-flight-ends
  double sample_time = 0.0;
  if (args.has("scenario")) {
    try {
      const auto scenario = config::load_scenario_file(args.get("scenario"));
      header.set_scenario_path(scenario.path);
      header.set_scenario_text(read_file(scenario.path));
      if (args.has("until-flight-ends")) {
        sample_time = scenario.governor.sample_time;
        last_step = static_cast<std::int64_t>(std::floor(scenario.duration / sample_time + 1e-9));
      }
    } catch (const config::ScenarioError& e) {
      std::cerr << "fgctl record: " << e.what() << '\n';
      return cli::kBadInput;
    }
  }
  dds::ParticipantConfig pc;
  pc.domain_id = args.get_int("domain");
  if (pc.domain_id < 0 || pc.domain_id > 232) throw cli::UsageError("fgctl record: --domain must be in 0..232");
  pc.vendor = dds::resolve_vendor(args.has("dds-vendor") ? args.get("dds-vendor") : "");
  pc.config_file = args.get("dds-config");
  pc.name = "fgctl-record";
  if (args.has("insecure") && args.has("keystore"))
    throw cli::UsageError("fgctl record: --insecure and --keystore: choose one");
  const std::string keystore = args.has("keystore") ? args.get("keystore") : dds::env_keystore_dir();
  if (!keystore.empty() && !args.has("insecure")) pc.security = dds::identity_files(keystore, args.get("identity"));
  header.set_domain_id(pc.domain_id);
  (*header.mutable_vendors())["fgctl"] = dds::vendor_name(pc.vendor);
  const double duration = args.has("duration") ? args.get_double("duration") : -1.0;
  const bool quiet = args.has("quiet");
  enter_recorder_class(recorder_batch, "record", quiet);  // as fgctl run's: never preempting the system it records
  auto participant = dds::Participant::create(pc);
  TopicTap tap(*participant, args.get("vehicle"));
  record::RecordWriter recorder(args.get("out"), header);
  services::RunAssembler run;  // the plant states recorded, for --until-flight-ends (a state off the
  if (last_step >= 0) run.expect(sample_time, last_step);  // scenario's steps and times is not the plant's)
  const auto sink = [&](const record::Sample& s) {
    recorder.append(s);
    if (last_step >= 0) run.add(s);
  };
  services::install_stop_handlers();
  const auto started = Clock::now();
  auto last_progress = started;
  std::optional<Clock::time_point> flight_ended_at;
  while (!services::stop_requested() &&
         (duration < 0 || std::chrono::duration<double>(Clock::now() - started).count() < duration)) {
    tap.wait_and_drain(50ms, sink);
    if (last_step >= 0 && !flight_ended_at && run.last_state() >= last_step) {
      flight_ended_at = Clock::now();
      if (!quiet)
        std::fprintf(stderr, "record: the plant's last state (step %lld) is recorded; 1 s more\n",
                     static_cast<long long>(last_step));
    }
    if (flight_ended_at && Clock::now() - *flight_ended_at > 1s) break;
    if (!quiet && Clock::now() - last_progress > 1s) {
      last_progress = Clock::now();
      std::fprintf(stderr, "record: %llu samples\n", static_cast<unsigned long long>(recorder.total()));
    }
  }
  tap.drain(sink);
  recorder.close();
  for (const auto& [topic, count] : recorder.counts())
    std::printf("%-26s %llu\n", topic.c_str(), static_cast<unsigned long long>(count));
  std::printf("%llu samples in %s\n", static_cast<unsigned long long>(recorder.total()), recorder.path().c_str());
  return cli::kOk;
}

int report_command(int argc, char** argv, int first) {
  cli::Args args("fgctl report",
                 "Rebuilds a run's outputs (summary.json, trajectory.csv, figures/) from its record file\n"
                 "alone: usage `fgctl report RECORD [--out DIR]`.",
                 {{"out", "DIR", "output folder (default: <record's folder>/report)", ""},
                  {"no-figures", "", "do not draw the figures", ""},
                  {"json", "", "print summary.json to stdout instead of the table", ""},
                  {"quiet", "", "no progress on stderr", ""}});
  std::string path;
  std::vector<char*> rest = {argv[0]};
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (path.empty() && !a.empty() && a[0] != '-' && (i == first || std::string(argv[i - 1]) != "--out")) path = a;
    else rest.push_back(argv[i]);
  }
  if (!args.parse(static_cast<int>(rest.size()), rest.data(), 1)) return cli::kOk;
  if (path.empty()) throw cli::UsageError("fgctl report: a RECORD file is required (see --help)");
  services::RunAssembler run;
  config::LoadedScenario scenario;
  RunDescription d;
  try {
    record::RecordReader reader(path);
    const auto& header = reader.header();
    if (header.scenario_text().empty())
      throw record::RecordError(path + ": the record holds no scenario (record with --scenario)");
    scenario = config::parse_scenario(header.scenario_text(), header.scenario_path());
    d.controller = header.controller();
    d.horizon = header.horizon();
    d.mode = header.mode();
    d.vendor = vendor_label(header);
    d.run_id = header.run_id();
    d.domain_id = header.domain_id();
    d.vehicle_id = header.vehicle_id();
    d.dds_security = header.dds_security();
    // The run may have flown longer than the scenario (--duration): only the step counter bounds seq.
    run.expect(scenario.governor.sample_time, std::numeric_limits<int>::max());
    record::Sample sample;
    while (reader.next(&sample)) run.add(sample);
    if (reader.truncated())
      std::cerr << "fgctl report: " << path << ": the last entry was cut short (" << reader.truncated_bytes()
                << " bytes); the " << reader.samples_read() << " before it are used\n";
  } catch (const record::RecordError& e) {
    std::cerr << "fgctl report: " << e.what() << '\n';
    return cli::kBadInput;
  } catch (const config::ScenarioError& e) {
    std::cerr << "fgctl report: the record's scenario: " << e.what() << '\n';
    return cli::kBadInput;
  }
  if (run.contiguous_steps() < 0) {
    std::cerr << "fgctl report: " << path << ": no plant state recorded\n";
    return cli::kBadInput;
  }
  const std::string out_dir =
      args.has("out") ? args.get("out") : (std::filesystem::path(path).parent_path() / "report").string();
  const record::RunSummary summary = write_run_outputs(run, scenario, d, out_dir);
  if (!args.has("no-figures")) write_figures(out_dir, args.has("quiet"));
  print_run(summary, out_dir, args.has("json"));
  return summary.safety().violations() == 0 ? cli::kOk : cli::kSafetyViolated;
}

}  // namespace fg::fgctl
