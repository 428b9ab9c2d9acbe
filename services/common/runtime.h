#pragma once
// What every service shares: the standard options (standard_options(): the scenario, the domain, the
// DDS vendor and its config, the vehicle, the run id, DDS Security, the log level, real-time
// priority), logging with levels to stderr, and a clean stop on SIGINT/SIGTERM.
#include "common/cli/args.h"
#include "common/config/scenario.h"
#include "common/dds/participant.h"

#include <atomic>
#include <cstdarg>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fg::services {

enum class LogLevel { kError, kWarn, kInfo, kDebug };

class Log {
 public:
  static void configure(const std::string& service, LogLevel level);
  static LogLevel parse_level(const std::string& name);  // throws cli::UsageError
  static bool enabled(LogLevel level);
  static void write(LogLevel level, const char* format, ...) __attribute__((format(printf, 2, 3)));
};

#define FG_LOG_ERROR(...) ::fg::services::Log::write(::fg::services::LogLevel::kError, __VA_ARGS__)
#define FG_LOG_WARN(...) ::fg::services::Log::write(::fg::services::LogLevel::kWarn, __VA_ARGS__)
#define FG_LOG_INFO(...) ::fg::services::Log::write(::fg::services::LogLevel::kInfo, __VA_ARGS__)
#define FG_LOG_DEBUG(...) ::fg::services::Log::write(::fg::services::LogLevel::kDebug, __VA_ARGS__)

// Set by SIGINT/SIGTERM once install_stop_handlers() ran.
bool stop_requested();
void install_stop_handlers();

// The vehicle id when none is given: the key of every topic, in every service and fgctl command.
inline constexpr const char* kDefaultVehicleId = "uav0";

// The standard options, to be appended to a service's own.
std::vector<cli::OptionSpec> standard_options();

struct ServiceContext {
  config::LoadedScenario scenario;
  std::unique_ptr<dds::Participant> participant;
  std::string vehicle_id;
  std::uint64_t run_id = 0;  // --run-id (0: none)
};

// The QoS options of a service writer: the profile's, with a writer history deep enough that a
// slower reliable reader (the recorder) gets again what it missed; each service's own readers keep
// the profile's depth (the latest sample). The per-step topics (state, command, status, safety; at
// most a few hundred bytes a sample) keep 1024 samples: a third of a second of a lockstep loop at
// its fastest (about 3000 steps/s here), twenty seconds at Ts = 50 ms. The trajectories (NMPC
// request and solution, up to 38 kB at N = 200) keep 32.
dds::QosOptions writer_options();
dds::QosOptions trajectory_writer_options();
// The QoS options of a reader that never looks at its deadline or its writers' liveliness
// (QosOptions::unwatched): the nmpc's requests, the plant's commands, fgctl's recorder.
dds::QosOptions unwatched_reader_options();
// fg/mission/target's writers and readers: kTargetHistoryDepth deep (on its latched profile), so
// that a governor that joins late still gets a whole mission's targets.
inline constexpr int kTargetHistoryDepth = 16;
dds::QosOptions target_qos_options();

// Parses the standard options' values: loads the scenario, creates the participant. Throws
// cli::UsageError (bad flag value), config::ScenarioError (bad scenario), dds::DdsError.
ServiceContext make_context(const cli::Args& args, const std::string& service);

// Which participant wrote a sample, from the discovery of `participant` (MapOwner::WriterService):
// its name when its identity is of `run_id` (any run when 0), "" when not, nullopt until discovery
// has seen it. Names once found are kept.
std::function<std::optional<std::string>(const std::string& writer)> writer_service(dds::Participant& participant,
                                                                                    std::uint64_t run_id);

// Logs (warn) the samples of another run each reader dropped (dds::ReaderStatus::other_run), when
// any did: a system of another run writes on this domain.
void log_other_runs(std::initializer_list<std::pair<const char*, dds::ReaderStatus>> readers);

// Runs `body` with the error handling every service main shares: usage errors exit 2, bad files 3,
// DDS or other failures 1, each with one line naming the problem.
int run_service(const std::string& service, int argc, char** argv, int (*body)(int, char**));

}  // namespace fg::services
