#include "services/fgctl/topic_tap.h"

#include "services/common/runtime.h"

#include <chrono>

namespace fg::fgctl {

std::int64_t system_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct TopicTap::Readers {
  template <class T>
  struct Tap {
    std::string topic;
    std::unique_ptr<dds::Reader<T>> reader;
  };
  Tap<dds::PlantState> state;
  Tap<dds::ControlCommand> command;
  Tap<dds::TargetReference> target;
  Tap<dds::ObstacleMap> obstacles;
  Tap<dds::NmpcRequest> request;
  Tap<dds::NmpcSolution> solution;
  Tap<dds::GovernorStatus> status;
  Tap<dds::SafetyStatus> safety;

  template <class T>
  static void open(Tap<T>& tap, dds::Participant& p, const char* topic, dds::QosProfile profile, int depth,
                   const std::string& vehicle) {
    dds::QosOptions options = services::unwatched_reader_options();  // a recorder reports neither
    options.history_depth = depth;
    tap.topic = topic;
    tap.reader = p.reader<T>(topic, profile, options, {vehicle});
  }

  template <class T>
  static int drain(Tap<T>& tap, const Sink& sink) {
    int n = 0;
    T message;
    dds::SampleInfo info;
    while (tap.reader->take(message, &info)) {
      const std::int64_t received = info.reception_timestamp_ns > 0 ? info.reception_timestamp_ns : system_now_ns();
      sink(record::make_sample(message, tap.topic, received, info.source_timestamp_ns, info.writer));
      ++n;
    }
    return n;
  }
};

TopicTap::TopicTap(dds::Participant& p, const std::string& vehicle, int depth) : readers_(std::make_unique<Readers>()) {
  auto& r = *readers_;
  Readers::open(r.state, p, dds::topics::kPlantState, dds::QosProfile::kState, depth, vehicle);
  Readers::open(r.command, p, dds::topics::kControlCommand, dds::QosProfile::kCommand, depth, vehicle);
  Readers::open(r.target, p, dds::topics::kTarget, dds::QosProfile::kLatched, depth, vehicle);
  Readers::open(r.obstacles, p, dds::topics::kObstacles, dds::QosProfile::kLatched, 16, vehicle);
  Readers::open(r.request, p, dds::topics::kNmpcRequest, dds::QosProfile::kRequestReply, depth, vehicle);
  Readers::open(r.solution, p, dds::topics::kNmpcSolution, dds::QosProfile::kRequestReply, depth, vehicle);
  Readers::open(r.status, p, dds::topics::kGovernorStatus, dds::QosProfile::kStatus, depth, vehicle);
  Readers::open(r.safety, p, dds::topics::kSafety, dds::QosProfile::kReliableLog, depth, vehicle);
}

TopicTap::~TopicTap() = default;

int TopicTap::drain(const Sink& sink) {
  auto& r = *readers_;
  // Inputs of a step before what answers it: target, map, state, then request, solution, command.
  return Readers::drain(r.target, sink) + Readers::drain(r.obstacles, sink) + Readers::drain(r.state, sink) +
         Readers::drain(r.request, sink) + Readers::drain(r.solution, sink) + Readers::drain(r.command, sink) +
         Readers::drain(r.status, sink) + Readers::drain(r.safety, sink);
}

int TopicTap::wait_and_drain(std::chrono::nanoseconds timeout, const Sink& sink) {
  readers_->state.reader->wait(timeout);
  return drain(sink);
}

std::map<std::string, std::uint64_t> TopicTap::rejected() const {
  std::map<std::string, std::uint64_t> out;
  for (const auto& [topic, status] : statuses()) out[topic] = status.rejected;
  return out;
}

std::uint64_t TopicTap::other_run() const {
  std::uint64_t total = 0;
  for (const auto& [topic, status] : statuses()) total += status.other_run;
  return total;
}

std::map<std::string, dds::ReaderStatus> TopicTap::statuses() const {
  const auto& r = *readers_;
  return {{r.state.topic, r.state.reader->status()},     {r.command.topic, r.command.reader->status()},
          {r.target.topic, r.target.reader->status()},   {r.obstacles.topic, r.obstacles.reader->status()},
          {r.request.topic, r.request.reader->status()}, {r.solution.topic, r.solution.reader->status()},
          {r.status.topic, r.status.reader->status()},   {r.safety.topic, r.safety.reader->status()}};
}

}  // namespace fg::fgctl
