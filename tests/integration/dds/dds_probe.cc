// dds_probe: a writer process for the DDS integration tests. Writes periodically on the given
// vendor and domain until --seconds pass (it always stops by itself):
//   --topics command (default): fg/control/command with the command profile and the given deadline
//     and lease, so a test can kill it and watch the reader notice;
//   --topics all: one sample of every topic type on its fg/ topic (state profile), for tests that
//     look at the wire;
//   --topics map-reader: writes nothing; a reliable reader of fg/perception/obstacles (state
//     profile) that a test can freeze (SIGSTOP) to stall a writer;
//   --topics forged-states: fg/plant/state for vehicle --vehicle (default uav0) as the plant writes
//     it, but forged: in turn seq 2^40 and seq 10^6 (their sim times consistent), and seq 12 with a
//     sim time of 999 s, each holding the vehicle at rest at the origin (a NaN time never leaves a
//     writer of the API, and readers drop it at the boundary: validate_test). They carry the run id
//     of the first real state seen, copied off the wire as an intruder would.
//   --keystore DIR --identity NAME: DDS Security with that identity (keystore.h); else none.
//   --topics command-reader: reads fg/control/command of vehicle --vehicle for --seconds, then prints
//     how many it read.
//   --topics command: writes fg/control/command for vehicle --command-vehicle (default probe).
//   --topics forged-commands: fg/control/command for vehicle --vehicle answering each plant state it
//     sees, seq as the governor's, run id copied off the wire, with thrust and torque far outside
//     the actuator limits (u = [10^4, 50]); seeing none within 20 ms, blind, the next seq.
//   --topics forged-all: forged-commands, and with each command an empty fg/perception/obstacles of
//     version 2^64-1 and a fg/mission/target 100 m away, each with the QoS its service writes it
//     with; a writer that DDS Security refuses is said and left out. At the end it prints, per
//     topic, the most readers its writer ever matched ("matched: command N map N target N").
//   --topics forged-maps: once it has read a map of the run's perception (latched), every
//     --period-ms an empty map with its run id, in turn of the next version and of version 2^64-1.
//   dds_probe --vendor cyclonedds|fastdds --domain N [--topics
//   command|all|map-reader|forged-states|forged-commands|forged-all|forged-maps] [--period-ms 20]
//             [--deadline-ms 100] [--lease-ms 500] [--seconds 30]
#include "common/dds/keystore.h"
#include "common/dds/participant.h"
#include "tests/unit/dds/samples.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace {

volatile std::sig_atomic_t g_stopped = 0;  // forged-all: SIGTERM ends the loop and prints the counts
void on_sigterm(int) { g_stopped = 1; }

// A writer of `topic`, or none when the participant may not write it (DDS Security): said on stderr.
template <class T>
std::unique_ptr<fg::dds::Writer<T>> writer_if_allowed(fg::dds::Participant& participant, const char* topic,
                                                      fg::dds::QosProfile profile,
                                                      const fg::dds::QosOptions& options = {}) {
  try {
    return participant.writer<T>(topic, profile, options);
  } catch (const fg::dds::DdsError& e) {
    std::fprintf(stderr, "dds_probe: no writer of %s: %s\n", topic, e.what());
    return nullptr;
  }
}

// A command as the governor's, for `vehicle`, with thrust and torque far outside the actuator limits.
fg::dds::ControlCommand forged_command(const std::string& vehicle) {
  fg::dds::ControlCommand command;
  command.vehicle_id = vehicle;
  command.u = {1e4, 50.0};
  command.source = fg::dds::CommandSource::kNmpc;
  return command;
}

template <class T>
void write_counting(fg::dds::Writer<T>* writer, const T& message, int* most_matched) {
  if (writer == nullptr) return;
  writer->write(message);
  *most_matched = std::max(*most_matched, writer->status().matched_readers);
}

int usage(const char* problem) {
  std::fprintf(stderr,
               "dds_probe: %s\nusage: dds_probe --vendor cyclonedds|fastdds --domain N [--topics "
               "command|all|map-reader|forged-states|forged-commands] "
               "[--period-ms 20] [--deadline-ms 100] [--lease-ms 500] [--seconds 30]\n",
               problem);
  return 2;
}

// One writer per topic type, each writing its test sample.
class EveryTopicWriter {
 public:
  explicit EveryTopicWriter(fg::dds::Participant& participant)
      : plant_(make<fg::dds::PlantState>(participant)),
        command_(make<fg::dds::ControlCommand>(participant)),
        target_(make<fg::dds::TargetReference>(participant)),
        map_(make<fg::dds::ObstacleMap>(participant)),
        request_(make<fg::dds::NmpcRequest>(participant)),
        solution_(make<fg::dds::NmpcSolution>(participant)),
        governor_(make<fg::dds::GovernorStatus>(participant)),
        safety_(make<fg::dds::SafetyStatus>(participant)) {}

  void write() {
    using fg::dds::testing::sample;
    plant_->write(sample<fg::dds::PlantState>());
    command_->write(sample<fg::dds::ControlCommand>());
    target_->write(sample<fg::dds::TargetReference>());
    map_->write(sample<fg::dds::ObstacleMap>());
    request_->write(sample<fg::dds::NmpcRequest>());
    solution_->write(sample<fg::dds::NmpcSolution>());
    governor_->write(sample<fg::dds::GovernorStatus>());
    safety_->write(sample<fg::dds::SafetyStatus>());
  }

 private:
  template <class T>
  static std::unique_ptr<fg::dds::Writer<T>> make(fg::dds::Participant& participant) {
    return participant.writer<T>(fg::dds::testing::topic_of<T>(), fg::dds::QosProfile::kState);
  }
  std::unique_ptr<fg::dds::Writer<fg::dds::PlantState>> plant_;
  std::unique_ptr<fg::dds::Writer<fg::dds::ControlCommand>> command_;
  std::unique_ptr<fg::dds::Writer<fg::dds::TargetReference>> target_;
  std::unique_ptr<fg::dds::Writer<fg::dds::ObstacleMap>> map_;
  std::unique_ptr<fg::dds::Writer<fg::dds::NmpcRequest>> request_;
  std::unique_ptr<fg::dds::Writer<fg::dds::NmpcSolution>> solution_;
  std::unique_ptr<fg::dds::Writer<fg::dds::GovernorStatus>> governor_;
  std::unique_ptr<fg::dds::Writer<fg::dds::SafetyStatus>> safety_;
};

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> args{
      {"--vendor", ""},         {"--domain", ""},      {"--topics", "command"},       {"--period-ms", "20"},
      {"--deadline-ms", "100"}, {"--lease-ms", "500"}, {"--seconds", "30"},           {"--vehicle", "uav0"},
      {"--keystore", ""},       {"--identity", ""},    {"--command-vehicle", "probe"}};
  for (int i = 1; i < argc; i += 2) {
    if (args.count(argv[i]) == 0 || i + 1 >= argc) return usage((std::string("bad argument ") + argv[i]).c_str());
    args[argv[i]] = argv[i + 1];
  }
  if (args["--domain"].empty()) return usage("--domain is required");
  if (args["--topics"] != "command" && args["--topics"] != "all" && args["--topics"] != "map-reader" &&
      args["--topics"] != "forged-states" && args["--topics"] != "forged-commands" &&
      args["--topics"] != "forged-all" && args["--topics"] != "forged-maps" && args["--topics"] != "command-reader")
    return usage(
        "--topics must be command, all, map-reader, forged-states, forged-commands, forged-all, forged-maps or "
        "command-reader");
  try {
    fg::dds::ParticipantConfig config;
    config.vendor = fg::dds::resolve_vendor(args["--vendor"]);
    config.domain_id = std::stoi(args["--domain"]);
    config.name = "dds-probe";
    if (!args["--identity"].empty()) config.security = fg::dds::identity_files(args["--keystore"], args["--identity"]);
    const auto period = std::chrono::milliseconds(std::stoi(args["--period-ms"]));
    const auto stop_at = std::chrono::steady_clock::now() + std::chrono::seconds(std::stoi(args["--seconds"]));
    fg::dds::QosOptions options;
    options.deadline = std::chrono::milliseconds(std::stoi(args["--deadline-ms"]));
    options.liveliness_lease = std::chrono::milliseconds(std::stoi(args["--lease-ms"]));

    auto participant = fg::dds::Participant::create(config);
    if (args["--topics"] == "map-reader") {
      auto reader = participant->reader<fg::dds::ObstacleMap>(fg::dds::topics::kObstacles, fg::dds::QosProfile::kState);
      std::printf("dds_probe: reading %s on domain %d with %s\n", fg::dds::topics::kObstacles, config.domain_id,
                  fg::dds::vendor_name(config.vendor));
      std::fflush(stdout);
      fg::dds::ObstacleMap map;
      while (std::chrono::steady_clock::now() < stop_at) {
        while (reader->take(map)) {
        }
        std::this_thread::sleep_for(period);
      }
      return 0;
    }
    if (args["--topics"] == "forged-states") {
      auto writer = participant->writer<fg::dds::PlantState>(fg::dds::topics::kPlantState, fg::dds::QosProfile::kState);
      std::printf("dds_probe: forging %s for %s on domain %d with %s\n", fg::dds::topics::kPlantState,
                  args["--vehicle"].c_str(), config.domain_id, fg::dds::vendor_name(config.vendor));
      std::fflush(stdout);
      auto states = participant->reader<fg::dds::PlantState>(fg::dds::topics::kPlantState, fg::dds::QosProfile::kState);
      fg::dds::PlantState state;
      while (!states->take_within(state, std::chrono::milliseconds(100)))
        if (std::chrono::steady_clock::now() >= stop_at) return 0;
      std::printf("dds_probe: the run is %s\n", fg::dds::run_id_text(state.run_id).c_str());
      std::fflush(stdout);
      state.vehicle_id = args["--vehicle"];
      state.x.assign(6, 0.0);
      state.u_applied = {19.62, 0.0};
      const std::int64_t seqs[] = {std::int64_t{1} << 40, 1000000, 12};
      for (int i = 0; std::chrono::steady_clock::now() < stop_at; ++i) {
        state.seq = seqs[i % 3];
        state.sim_time_s = i % 3 == 2 ? 999.0 : static_cast<double>(state.seq) * 0.05;
        writer->write(state);
        std::this_thread::sleep_for(period);
      }
      return 0;
    }
    if (args["--topics"] == "command-reader") {
      auto reader =
          participant->reader<fg::dds::ControlCommand>(fg::dds::topics::kControlCommand, fg::dds::QosProfile::kCommand,
                                                       {}, fg::dds::ReaderOptions(args["--vehicle"]));
      std::printf("dds_probe: reading %s on domain %d with %s\n", fg::dds::topics::kControlCommand, config.domain_id,
                  fg::dds::vendor_name(config.vendor));
      std::fflush(stdout);
      fg::dds::ControlCommand command;
      long read = 0;
      while (std::chrono::steady_clock::now() < stop_at)
        if (reader->take_within(command, period)) ++read;
      std::printf("dds_probe: read %ld commands\n", read);
      return 0;
    }
    if (args["--topics"] == "forged-commands") {
      auto writer =
          participant->writer<fg::dds::ControlCommand>(fg::dds::topics::kControlCommand, fg::dds::QosProfile::kCommand);
      auto states = participant->reader<fg::dds::PlantState>(fg::dds::topics::kPlantState, fg::dds::QosProfile::kState);
      std::printf("dds_probe: forging %s for %s on domain %d with %s\n", fg::dds::topics::kControlCommand,
                  args["--vehicle"].c_str(), config.domain_id, fg::dds::vendor_name(config.vendor));
      std::fflush(stdout);
      fg::dds::PlantState state;
      fg::dds::ControlCommand command = forged_command(args["--vehicle"]);
      while (std::chrono::steady_clock::now() < stop_at) {
        if (states->take_within(state, std::chrono::milliseconds(20))) {
          command.seq = state.seq;
          command.run_id = state.run_id;
        } else {
          ++command.seq;  // blind (no state seen, as under DDS Security): the next step's, guessed
        }
        writer->write(command);
      }
      return 0;
    }
    if (args["--topics"] == "forged-maps") {
      namespace t = fg::dds::topics;
      auto writer = participant->writer<fg::dds::ObstacleMap>(t::kObstacles, fg::dds::QosProfile::kLatched);
      auto maps = participant->reader<fg::dds::ObstacleMap>(t::kObstacles, fg::dds::QosProfile::kLatched);
      std::printf("dds_probe: forging %s for %s on domain %d with %s\n", t::kObstacles, args["--vehicle"].c_str(),
                  config.domain_id, fg::dds::vendor_name(config.vendor));
      std::fflush(stdout);
      std::optional<fg::dds::ObstacleMap> real;
      fg::dds::ObstacleMap m;
      int forged = 0;
      while (std::chrono::steady_clock::now() < stop_at) {
        while (maps->take_within(m, period))
          if (m.vehicle_id == args["--vehicle"] && !m.obstacles.empty()) real = m;  // not one of its own
        if (!real) continue;
        fg::dds::ObstacleMap empty = *real;
        empty.obstacles.clear();
        // One a period, in turn (a reader keeps the latest map only): the next version, then 2^64-1.
        empty.version = forged % 2 == 0 ? real->version + 1 : ~std::uint64_t{0};
        writer->write(empty);
        if (++forged == 2) {
          std::printf("dds_probe: forging over v%llu of run %s\n", static_cast<unsigned long long>(real->version),
                      fg::dds::run_id_text(real->run_id).c_str());
          std::fflush(stdout);
        }
      }
      return 0;
    }
    if (args["--topics"] == "forged-all") {
      namespace t = fg::dds::topics;
      fg::dds::QosOptions target_qos;
      target_qos.history_depth = 16;  // as fgctl run's mission
      const auto commands =
          writer_if_allowed<fg::dds::ControlCommand>(*participant, t::kControlCommand, fg::dds::QosProfile::kCommand);
      const auto maps =
          writer_if_allowed<fg::dds::ObstacleMap>(*participant, t::kObstacles, fg::dds::QosProfile::kLatched);
      const auto targets = writer_if_allowed<fg::dds::TargetReference>(*participant, t::kTarget,
                                                                       fg::dds::QosProfile::kLatched, target_qos);
      std::unique_ptr<fg::dds::Reader<fg::dds::PlantState>> states;
      try {
        states = participant->reader<fg::dds::PlantState>(t::kPlantState, fg::dds::QosProfile::kState);
      } catch (const fg::dds::DdsError& e) {
        std::fprintf(stderr, "dds_probe: no reader of %s: %s\n", t::kPlantState, e.what());
      }
      std::printf("dds_probe: forging commands, maps and targets for %s on domain %d with %s\n",
                  args["--vehicle"].c_str(), config.domain_id, fg::dds::vendor_name(config.vendor));
      std::fflush(stdout);
      fg::dds::PlantState state;
      fg::dds::ControlCommand command = forged_command(args["--vehicle"]);
      fg::dds::ObstacleMap map;
      map.vehicle_id = args["--vehicle"];
      map.version = ~std::uint64_t{0};
      map.vehicle_radius = 0.1;
      fg::dds::TargetReference target;
      target.vehicle_id = args["--vehicle"];
      target.r = {100.0, 100.0, 0.0};
      int matched_commands = 0, matched_maps = 0, matched_targets = 0;
      std::signal(SIGTERM, on_sigterm);
      while (!g_stopped && std::chrono::steady_clock::now() < stop_at) {
        if (states && states->take_within(state, std::chrono::milliseconds(20))) {
          command.seq = state.seq;
          command.run_id = map.run_id = target.run_id = state.run_id;
        } else {
          ++command.seq;
          std::this_thread::sleep_for(std::chrono::milliseconds(states ? 0 : 20));
        }
        target.seq = command.seq;
        write_counting(commands.get(), command, &matched_commands);
        write_counting(maps.get(), map, &matched_maps);
        write_counting(targets.get(), target, &matched_targets);
      }
      std::printf("dds_probe: matched: command %d map %d target %d\n", matched_commands, matched_maps, matched_targets);
      std::fflush(stdout);
      return 0;
    }
    if (args["--topics"] == "all") {
      EveryTopicWriter writers(*participant);
      std::printf("dds_probe: writing every topic on domain %d with %s\n", config.domain_id,
                  fg::dds::vendor_name(config.vendor));
      std::fflush(stdout);
      while (std::chrono::steady_clock::now() < stop_at) {
        writers.write();
        std::this_thread::sleep_for(period);
      }
      return 0;
    }
    auto writer = participant->writer<fg::dds::ControlCommand>(fg::dds::topics::kControlCommand,
                                                               fg::dds::QosProfile::kCommand, options);
    fg::dds::ControlCommand command;
    command.vehicle_id = args["--command-vehicle"];
    command.u = {1.0, 2.0};
    command.source = fg::dds::CommandSource::kNmpc;
    std::printf("dds_probe: writing on domain %d with %s\n", config.domain_id, fg::dds::vendor_name(config.vendor));
    std::fflush(stdout);
    while (std::chrono::steady_clock::now() < stop_at) {
      writer->write(command);
      ++command.seq;
      std::this_thread::sleep_for(period);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_probe: %s\n", e.what());
    return 1;
  }
}
