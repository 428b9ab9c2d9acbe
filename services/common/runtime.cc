#include "services/common/runtime.h"

#include "common/dds/config_file.h"
#include "common/dds/keystore.h"

#include <sched.h>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <thread>

namespace fg::services {
namespace {

std::atomic<bool> g_stop{false};
std::string g_service = "fg";
LogLevel g_level = LogLevel::kInfo;

extern "C" void on_stop_signal(int) { g_stop.store(true); }

// --rt-priority: the calling thread, and so every thread the service creates after it (its DDS
// participant's among them), in SCHED_FIFO at `priority`; 0 keeps the class it was started in. A
// refusal (no CAP_SYS_NICE, RLIMIT_RTPRIO) leaves the service running, and says so. True when in.
bool enter_fifo_class(int priority) {
  if (priority == 0) return false;
  if (priority < sched_get_priority_min(SCHED_FIFO) || priority > sched_get_priority_max(SCHED_FIFO))
    throw cli::UsageError(
        "--rt-priority: must be 0 (the class the service was started in) or a SCHED_FIFO priority 1..99, not " +
        std::to_string(priority));
  struct sched_param param {};
  param.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) return true;
  FG_LOG_WARN("--rt-priority %d: SCHED_FIFO refused (%s); the service keeps its scheduling class", priority,
              std::strerror(errno));
  return false;
}

// The threads of this process named in `names` (their /proc comm) back in the normal class. A
// thread names itself once it runs, so a participant just made may not show them all yet (about
// one start in five shows none): they are looked for until each name was seen, for at
// most `patience`. Returns the names never seen.
std::vector<std::string> leave_fifo_class(const std::vector<std::string>& names, std::chrono::milliseconds patience) {
  std::set<std::string> unseen(names.begin(), names.end());
  std::set<pid_t> moved;
  const auto give_up = std::chrono::steady_clock::now() + patience;
  for (;;) {
    std::error_code error;
    for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", error)) {
      std::ifstream comm_file(task.path() / "comm");
      std::string comm;
      std::getline(comm_file, comm);
      if (std::find(names.begin(), names.end(), comm) == names.end()) continue;
      const pid_t tid = static_cast<pid_t>(std::stol(task.path().filename().string()));
      struct sched_param param {};
      if (moved.count(tid) || sched_setscheduler(tid, SCHED_OTHER, &param) != 0) continue;
      moved.insert(tid);
      unseen.erase(comm);
    }
    if (unseen.empty() || std::chrono::steady_clock::now() >= give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return {unseen.begin(), unseen.end()};
}

const char* level_name(LogLevel level) {
  switch (level) {
    case LogLevel::kError:
      return "error";
    case LogLevel::kWarn:
      return "warn";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kDebug:
      return "debug";
  }
  return "?";
}

}  // namespace

void Log::configure(const std::string& service, LogLevel level) {
  g_service = service;
  g_level = level;
}

LogLevel Log::parse_level(const std::string& name) {
  if (name == "error") return LogLevel::kError;
  if (name == "warn") return LogLevel::kWarn;
  if (name == "info") return LogLevel::kInfo;
  if (name == "debug") return LogLevel::kDebug;
  throw cli::UsageError("--log-level: unknown level '" + name + "' (known: error, warn, info, debug)");
}

bool Log::enabled(LogLevel level) { return static_cast<int>(level) <= static_cast<int>(g_level); }

void Log::write(LogLevel level, const char* format, ...) {
  if (!enabled(level)) return;
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  std::tm local{};
  localtime_r(&now.tv_sec, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%H:%M:%S", &local);
  char message[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(message, sizeof message, format, args);
  va_end(args);
  std::fprintf(stderr, "%s.%03ld %s %s: %s\n", stamp, now.tv_nsec / 1000000, g_service.c_str(), level_name(level),
               message);
}

bool stop_requested() { return g_stop.load(); }

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

std::vector<cli::OptionSpec> standard_options() {
  return {
      {"scenario", "FILE", "scenario file (protobuf text format)", ""},
      {"domain", "ID", "DDS domain id (0..232)", "0"},
      {"dds-vendor", "NAME", "cyclonedds | fastdds (default: $FG_DDS_VENDOR, else cyclonedds)", ""},
      {"dds-config", "FILE", "vendor XML config (default: built-in loopback only, no multicast)", ""},
      {"vehicle", "ID", "vehicle id (the key of every topic)", kDefaultVehicleId},
      {"run-id", "HEX",
       "the run's identity (1..16 hex digits; fgctl run passes its own): stamped on every sample written, samples of "
       "another run dropped and counted; 0: none, samples of any run taken",
       "0"},
      {"keystore", "DIR",
       "DDS Security: the keystore (fgctl security create-keystore) whose identity the service takes (default: "
       "$FG_KEYSTORE)",
       ""},
      {"identity", "NAME", "the keystore's identity to take (default: the service's name)", ""},
      {"insecure", "",
       "no DDS Security, said once at start (without --keystore and $FG_KEYSTORE, the service warns that it runs so)",
       ""},
      {"log-level", "LEVEL", "error | warn | info | debug", "info"},
      {"rt-priority", "P",
       "run the service in SCHED_FIFO at priority P (1..99), all but the DDS vendor's housekeeping threads; 0: the "
       "class it was started in",
       "0"}};
}

dds::QosOptions writer_options() {
  dds::QosOptions o;
  o.history_depth = 1024;
  return o;
}

dds::QosOptions trajectory_writer_options() {
  dds::QosOptions o;
  o.history_depth = 32;
  return o;
}

dds::QosOptions target_qos_options() {
  dds::QosOptions o;
  o.history_depth = kTargetHistoryDepth;
  return o;
}

dds::QosOptions unwatched_reader_options() {
  dds::QosOptions o;
  o.unwatched = true;
  return o;
}

std::function<std::optional<std::string>(const std::string& writer)> writer_service(dds::Participant& participant,
                                                                                    std::uint64_t run_id) {
  auto known = std::make_shared<std::map<std::string, std::string>>();  // GUID prefix -> name, "" not of the run
  return [&participant, run_id, known](const std::string& writer) -> std::optional<std::string> {
    const std::string prefix = writer.substr(0, 24);
    if (const auto it = known->find(prefix); it != known->end()) return it->second;
    for (const auto& p : participant.discovered_participants(std::chrono::nanoseconds(0))) {
      if (p.guid_prefix != prefix) continue;
      const bool of_run = p.identity && (run_id == 0 || p.identity->run_id == run_id);
      return (*known)[prefix] = of_run ? p.name : "";
    }
    return std::nullopt;
  };
}

void log_other_runs(std::initializer_list<std::pair<const char*, dds::ReaderStatus>> readers) {
  for (const auto& [topic, status] : readers)
    if (status.other_run > 0)
      FG_LOG_WARN("%llu samples of another run on %s ignored (not this run's id): another system writes on this domain",
                  static_cast<unsigned long long>(status.other_run), topic);
}

ServiceContext make_context(const cli::Args& args, const std::string& service) {
  Log::configure(service, Log::parse_level(args.get("log-level")));
  const int rt_priority = args.get_int("rt-priority");
  const bool in_fifo = enter_fifo_class(rt_priority);  // before the participant creates its threads
  if (!args.has("scenario")) throw cli::UsageError(service + ": --scenario FILE is required (see --help)");
  ServiceContext c;
  c.scenario = config::load_scenario_file(args.get("scenario"));
  c.vehicle_id = args.get("vehicle");
  if (c.vehicle_id.empty() || static_cast<int>(c.vehicle_id.size()) > dds::bounds::kMaxVehicleId)
    throw cli::UsageError("--vehicle: must be 1.." + std::to_string(dds::bounds::kMaxVehicleId) + " characters");
  dds::ParticipantConfig pc;
  pc.domain_id = args.get_int("domain");
  if (pc.domain_id < 0 || pc.domain_id > 232) throw cli::UsageError("--domain: must be in 0..232");
  pc.vendor = dds::resolve_vendor(args.has("dds-vendor") ? args.get("dds-vendor") : "");
  pc.config_file = args.get("dds-config");
  pc.name = service;
  const std::optional<std::uint64_t> run_id = dds::parse_run_id(args.get("run-id"));
  if (!run_id) throw cli::UsageError("--run-id: '" + args.get("run-id") + "' is not 1..16 hex digits");
  pc.run_id = *run_id;
  c.run_id = *run_id;
  const std::string keystore = args.has("keystore") ? args.get("keystore") : dds::env_keystore_dir();
  if (args.has("insecure") && args.has("keystore")) throw cli::UsageError("--insecure and --keystore: choose one");
  if (args.has("identity") && keystore.empty())
    throw cli::UsageError("--identity needs --keystore DIR (or $FG_KEYSTORE)");
  if (!args.has("insecure") && !keystore.empty())
    pc.security = dds::identity_files(keystore, args.has("identity") ? args.get("identity") : service);
  else if (!args.has("insecure"))
    FG_LOG_WARN(
        "no DDS Security (no --keystore, $FG_KEYSTORE unset): any participant on domain %d may write this service's "
        "topics; "
        "--insecure says this is meant",
        pc.domain_id);
  c.participant = dds::Participant::create(pc);
  if (in_fifo) {
    const std::vector<std::string> housekeeping = c.participant->housekeeping_threads();
    const auto listed = [](const std::vector<std::string>& names) {
      std::string text;
      for (const auto& name : names) text += (text.empty() ? "" : ", ") + name;
      return text.empty() ? std::string("none named") : text;
    };
    FG_LOG_INFO("SCHED_FIFO at priority %d; the DDS vendor's housekeeping threads (%s) in the normal class",
                rt_priority, listed(housekeeping).c_str());
    if (const auto unseen = leave_fifo_class(housekeeping, std::chrono::seconds(1)); !unseen.empty())
      FG_LOG_WARN("housekeeping threads not found within 1 s, or not moved: %s", listed(unseen).c_str());
  }
  FG_LOG_INFO(
      "scenario %s, domain %d, vendor %s, vehicle %s, run %s, %s", c.scenario.name.c_str(), pc.domain_id,
      dds::vendor_name(pc.vendor), c.vehicle_id.c_str(), dds::run_id_text(pc.run_id).c_str(),
      pc.security.enabled() ? ("DDS Security as " + pc.security.identity_certificate).c_str() : "no DDS Security");
  return c;
}

int run_service(const std::string& service, int argc, char** argv, int (*body)(int, char**)) {
  try {
    install_stop_handlers();
    return body(argc, argv);
  } catch (const cli::UsageError& e) {
    const std::string what = e.what();  // cli::Args names the service itself
    std::cerr << (what.rfind(service + ": ", 0) == 0 ? what : service + ": " + what) << '\n';
    return cli::kUsage;
  } catch (const config::ScenarioError& e) {
    std::cerr << service << ": " << e.what() << '\n';
    return cli::kBadInput;
  } catch (const dds::ConfigFileError& e) {
    std::cerr << service << ": " << e.what() << '\n';
    return cli::kBadInput;
  } catch (const dds::DdsError& e) {
    std::cerr << service << ": DDS: " << e.what() << '\n';
    return cli::kFailure;
  } catch (const std::exception& e) {
    std::cerr << service << ": " << e.what() << '\n';
    return cli::kFailure;
  }
}

}  // namespace fg::services
