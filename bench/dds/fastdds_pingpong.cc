// The vendor's own round trip for fgnmpc's messages: fg/nmpc/request -> fg/nmpc/solution through
// Fast DDS's DDS API directly, with fastddsgen's types of idl/fg_msgs.idl, the built-in
// loopback-only participant of common/dds/fastdds, and the endpoint QoS its backend makes of the
// request/reply profile (common/dds/qos.h). DELIVERY waitset (the default): each side waits with
// DataReader::wait_for_unread_message, as that backend's Reader::wait does; what dds_roundtrip_bench
// measures through the API, less the API (run_dds_bench.sh sets the two side by side, as it does
// cyclone_pingpong's for Cyclone DDS). DELIVERY listener: each side takes in on_data_available, on
// the thread that delivers the sample, and pong answers from there, as the services do
// (ReaderOptions::on_data_available): a hop of the vendor's own with no hand-over to a thread of ours.
// Bounded: pong stops after MAX_SECONDS, ping after COUNT round trips.
//   fastdds_pingpong pong DOMAIN [MAX_SECONDS [DELIVERY]]
//   fastdds_pingpong ping DOMAIN RATE_HZ COUNT [DELIVERY]    (RATE_HZ 0: back to back)
#include "bench/dds/round_trip.h"
#include "common/dds/fastdds/participant_qos.h"
#include "common/dds/fastdds/qos_mapping.h"
#include "common/dds/messages.h"

#include "fastdds_msgs/fg_msgsPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <optional>
#include <thread>
#include <vector>

namespace {

namespace fdds = eprosima::fastdds::dds;
using fg::bench_dds::Clock;
using fg::bench_dds::Command;
using fg::bench_dds::Delivery;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

constexpr const char* kTool = "fastdds_pingpong";
constexpr const char* kAbout =
    "fg/nmpc/request -> fg/nmpc/solution through Fast DDS's DDS API alone (the vendor's own\n"
    "round trip for fgnmpc's messages and QoS); ping prints the p50 and p90 of COUNT round trips.\n"
    "waitset (the default): each side waits as the API's Reader::wait does; listener: each side\n"
    "takes on the delivering thread, and pong answers from there, as the services do.\n";

eprosima::fastrtps::Duration_t milliseconds(int ms) { return eprosima::fastrtps::Duration_t(0, ms * 1000000U); }

void answer_to(const fg::msg::NmpcRequest& request, fg::msg::NmpcSolution* answer) {
  answer->vehicle_id(request.vehicle_id());
  answer->seq(request.seq());
  answer->solved(true);
  answer->horizon(request.horizon());
  answer->state_dim(request.state_dim());
  answer->input_dim(request.input_dim());
  answer->states(request.warm_states());
  answer->inputs(request.warm_inputs());
}

// pong's listener: every request taken and answered on the thread that delivers it (from the
// moment it is given its writer; ping writes again until answered).
class Answerer : public fdds::DataReaderListener {
 public:
  void answer_with(fdds::DataWriter* writer) { writer_ = writer; }
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&request_, &info) == ReturnCode::RETCODE_OK) {
      fdds::DataWriter* writer = writer_.load();
      if (!info.valid_data || writer == nullptr) continue;
      answer_to(request_, &answer_);
      writer->write(&answer_);
    }
  }

 private:
  std::atomic<fdds::DataWriter*> writer_{nullptr};
  fg::msg::NmpcRequest request_;
  fg::msg::NmpcSolution answer_;
};

// ping's listener: every answer's seq to the clock, on the thread that delivered it.
class Arrivals : public fdds::DataReaderListener {
 public:
  explicit Arrivals(fg::bench_dds::AnswerClock* clock) : clock_(clock) {}
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&answer_, &info) == ReturnCode::RETCODE_OK) {
      if (info.valid_data) clock_->taken(answer_.seq());
    }
  }

 private:
  fg::bench_dds::AnswerClock* clock_;
  fg::msg::NmpcSolution answer_;
};

// The backend's participant and request/reply endpoints, made with Fast DDS's calls alone;
// `listener` (may be null) on the reader. Deleted with what it contains when it goes.
class Endpoints {
 public:
  Endpoints(long domain, bool ping, fdds::DataReaderListener* listener) {
    fg::dds::ParticipantConfig config;
    config.domain_id = static_cast<int>(domain);
    config.name = ping ? "fastdds_ping" : "fastdds_pong";
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<fdds::DomainId_t>(domain), fg::dds::fastdds::participant_qos(config));
    if (participant_ == nullptr) return;
    fdds::TypeSupport request_type(new fg::msg::NmpcRequestPubSubType());
    fdds::TypeSupport solution_type(new fg::msg::NmpcSolutionPubSubType());
    request_type.register_type(participant_);
    solution_type.register_type(participant_);
    fdds::Topic* requests = participant_->create_topic(fg::dds::topics::kNmpcRequest, request_type.get_type_name(),
                                                       fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* solutions = participant_->create_topic(fg::dds::topics::kNmpcSolution, solution_type.get_type_name(),
                                                        fdds::TOPIC_QOS_DEFAULT);
    if (requests == nullptr || solutions == nullptr) return;
    const fg::dds::QosPolicy policy = fg::dds::resolve_qos(fg::dds::QosProfile::kRequestReply, {});
    writer = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)
                 ->create_datawriter(ping ? requests : solutions, fg::dds::fastdds::writer_qos(policy));
    reader = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)
                 ->create_datareader(ping ? solutions : requests, fg::dds::fastdds::reader_qos(policy), listener,
                                     listener ? fdds::StatusMask::data_available() : fdds::StatusMask::none());
  }
  ~Endpoints() {
    if (participant_ == nullptr) return;
    if (reader != nullptr) reader->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Endpoints(const Endpoints&) = delete;
  Endpoints& operator=(const Endpoints&) = delete;

  bool ok() const { return reader != nullptr && writer != nullptr; }
  fdds::DataReader* reader = nullptr;
  fdds::DataWriter* writer = nullptr;

 private:
  fdds::DomainParticipant* participant_ = nullptr;
};

// Exit code 1: the run could not start (the arguments were fine).
int unavailable() {
  std::fprintf(stderr, "%s: could not create the DDS entities\n", kTool);
  return 1;
}

int pong(const Command& command) {
  const auto until = Clock::now() + std::chrono::seconds(command.max_seconds);
  Answerer answerer;
  const bool listened = command.delivery == Delivery::kListener;
  const Endpoints e(command.domain, false, listened ? &answerer : nullptr);
  if (!e.ok()) return unavailable();
  answerer.answer_with(e.writer);
  fg::msg::NmpcRequest request;
  fg::msg::NmpcSolution answer;
  fdds::SampleInfo info;
  while (Clock::now() < until) {
    if (listened) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    e.reader->wait_for_unread_message(milliseconds(50));
    while (e.reader->take_next_sample(&request, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data) continue;
      answer_to(request, &answer);
      e.writer->write(&answer);
    }
  }
  return 0;
}

int ping(const Command& command) {
  fg::bench_dds::AnswerClock clock;
  Arrivals arrivals(&clock);
  const bool listened = command.delivery == Delivery::kListener;
  const Endpoints e(command.domain, true, listened ? &arrivals : nullptr);
  if (!e.ok()) return unavailable();
  // The sizes of dds_roundtrip_bench's request: N = 5, 6 states, 2 inputs.
  fg::msg::NmpcRequest request;
  request.vehicle_id("bench");
  request.horizon(5);
  request.state_dim(6);
  request.input_dim(2);
  request.x(std::vector<double>(6, 0.5));
  request.warm_states(std::vector<double>(36, 0.25));
  request.warm_inputs(std::vector<double>(10, 0.125));
  request.deadline_s(0.05);
  const auto send = [&] {
    request.seq(request.seq() + 1);
    clock.expect(request.seq());
    const auto sent = Clock::now();
    e.writer->write(&request);
    return sent;
  };
  const auto answered = [&](std::chrono::nanoseconds timeout) -> std::optional<Clock::time_point> {
    if (listened) return clock.wait(timeout);
    fg::msg::NmpcSolution answer;
    fdds::SampleInfo info;
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until) {
      if (e.reader->take_next_sample(&answer, &info) != ReturnCode::RETCODE_OK) {
        e.reader->wait_for_unread_message(milliseconds(100));
        continue;
      }
      if (info.valid_data && answer.seq() == request.seq()) return Clock::now();
    }
    return std::nullopt;
  };
  return fg::bench_dds::measure_round_trips(kTool, command.rate_hz, command.count, send, answered);
}

}  // namespace

int main(int argc, char** argv) { return fg::bench_dds::run_tool(kTool, kAbout, argc, argv, &ping, &pong); }
