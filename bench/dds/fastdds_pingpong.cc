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

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

enum class Delivery { kWaitset, kListener };

int usage(const char* why) {
  std::fprintf(stderr,
               "fastdds_pingpong: %s\nusage: fastdds_pingpong pong DOMAIN [MAX_SECONDS [waitset|listener]]\n"
               "       fastdds_pingpong ping DOMAIN RATE_HZ COUNT [waitset|listener]\n",
               why);
  return 2;
}

// Exit code 1: the run could not start (the arguments were fine).
int unavailable() {
  std::fprintf(stderr, "%s: could not create the DDS entities\n", "fastdds_pingpong");
  return 1;
}

bool whole(const char* text, long low, long high, long* value) {
  char* end = nullptr;
  *value = std::strtol(text, &end, 10);
  return *text != '\0' && *end == '\0' && *value >= low && *value <= high;
}

bool delivery_named(const std::string& name, Delivery* delivery) {
  if (name == "waitset") *delivery = Delivery::kWaitset;
  else if (name == "listener") *delivery = Delivery::kListener;
  else return false;
  return true;
}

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

// ping's listener: the time the answer awaited was taken, on the thread that delivered it.
class Arrivals : public fdds::DataReaderListener {
 public:
  void expect(std::int64_t seq) {
    const std::lock_guard<std::mutex> lock(mutex_);
    awaited_ = seq;
    arrived_.reset();
  }
  std::optional<Clock::time_point> wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, timeout, [this] { return arrived_.has_value(); });
    return arrived_;
  }
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&answer_, &info) == ReturnCode::RETCODE_OK) {
      const auto now = Clock::now();
      if (!info.valid_data) continue;
      const std::lock_guard<std::mutex> lock(mutex_);
      if (answer_.seq() != awaited_) continue;
      arrived_ = now;
      changed_.notify_one();
    }
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::int64_t awaited_ = -1;
  std::optional<Clock::time_point> arrived_;
  fg::msg::NmpcSolution answer_;
};

struct Endpoints {
  fdds::DomainParticipant* participant = nullptr;
  fdds::DataReader* reader = nullptr;
  fdds::DataWriter* writer = nullptr;
  bool ok() const { return participant != nullptr && reader != nullptr && writer != nullptr; }
};

// The backend's participant and request/reply endpoints, made with Fast DDS's calls alone.
Endpoints open(long domain, bool ping, fdds::DataReaderListener* listener) {
  Endpoints e;
  fg::dds::ParticipantConfig config;
  config.domain_id = static_cast<int>(domain);
  config.name = ping ? "fastdds_ping" : "fastdds_pong";
  e.participant = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(domain), fg::dds::fastdds::participant_qos(config));
  if (e.participant == nullptr) return e;
  fdds::TypeSupport request_type(new fg::msg::NmpcRequestPubSubType());
  fdds::TypeSupport solution_type(new fg::msg::NmpcSolutionPubSubType());
  request_type.register_type(e.participant);
  solution_type.register_type(e.participant);
  fdds::Topic* requests = e.participant->create_topic(fg::dds::topics::kNmpcRequest, request_type.get_type_name(),
                                                      fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* solutions = e.participant->create_topic(fg::dds::topics::kNmpcSolution, solution_type.get_type_name(),
                                                       fdds::TOPIC_QOS_DEFAULT);
  if (requests == nullptr || solutions == nullptr) return e;
  const fg::dds::QosPolicy policy = fg::dds::resolve_qos(fg::dds::QosProfile::kRequestReply, {});
  e.writer = e.participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)
                 ->create_datawriter(ping ? requests : solutions, fg::dds::fastdds::writer_qos(policy));
  e.reader = e.participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)
                 ->create_datareader(ping ? solutions : requests, fg::dds::fastdds::reader_qos(policy), listener,
                                     listener ? fdds::StatusMask::data_available() : fdds::StatusMask::none());
  return e;
}

void close(const Endpoints& e) {
  if (e.participant == nullptr) return;
  e.participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(e.participant);
}

int pong(long domain, long max_seconds, Delivery delivery) {
  const auto until = Clock::now() + std::chrono::seconds(max_seconds);
  if (delivery == Delivery::kListener) {
    Answerer answerer;
    const Endpoints e = open(domain, false, &answerer);
    if (!e.ok()) {
      close(e);
      return unavailable();
    }
    answerer.answer_with(e.writer);
    while (Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    e.reader->set_listener(nullptr);
    close(e);
    return 0;
  }
  const Endpoints e = open(domain, false, nullptr);
  if (!e.ok()) {
    close(e);
    return unavailable();
  }
  fg::msg::NmpcRequest request;
  fg::msg::NmpcSolution answer;
  fdds::SampleInfo info;
  while (Clock::now() < until) {
    e.reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50000000));
    while (e.reader->take_next_sample(&request, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data) continue;
      answer_to(request, &answer);
      e.writer->write(&answer);
    }
  }
  close(e);
  return 0;
}

// The time the answer to `seq` came; none after `timeout` without it.
std::optional<Clock::time_point> answered(const Endpoints& e, Arrivals* arrivals, std::int64_t seq,
                                          std::chrono::milliseconds timeout) {
  if (arrivals != nullptr) return arrivals->wait(timeout);
  fg::msg::NmpcSolution answer;
  fdds::SampleInfo info;
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    if (e.reader->take_next_sample(&answer, &info) == ReturnCode::RETCODE_OK) {
      if (info.valid_data && answer.seq() == seq) return Clock::now();
      continue;
    }
    e.reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000));
  }
  return std::nullopt;
}

int ping(long domain, long rate_hz, long count, Delivery delivery) {
  Arrivals arrivals;
  Arrivals* listened = delivery == Delivery::kListener ? &arrivals : nullptr;
  const Endpoints e = open(domain, true, listened);
  if (!e.ok()) {
    close(e);
    return unavailable();
  }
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
    arrivals.expect(request.seq());
    const auto sent = Clock::now();
    e.writer->write(&request);
    return sent;
  };
  // Written again until answered: a volatile sample before the match completes is lost.
  bool warmed = false;
  for (int attempt = 0; attempt < 150 && !warmed; ++attempt) {
    send();
    warmed = answered(e, listened, request.seq(), std::chrono::milliseconds(100)).has_value();
  }
  int code = 0;
  std::vector<double> round_trips_us;
  const auto period = rate_hz > 0 ? std::chrono::nanoseconds(1000000000L / rate_hz) : std::chrono::nanoseconds(0);
  auto next = Clock::now();
  for (long i = 0; warmed && i < count; ++i) {
    if (rate_hz > 0) {
      next += period;
      std::this_thread::sleep_until(next);
    }
    const auto sent = send();
    const auto arrived = answered(e, listened, request.seq(), std::chrono::seconds(2));
    if (!arrived) {
      std::fprintf(stderr, "fastdds_pingpong: no answer to %lld within 2 s\n", static_cast<long long>(request.seq()));
      code = 1;
      break;
    }
    round_trips_us.push_back(std::chrono::duration<double, std::micro>(*arrived - sent).count());
  }
  if (!warmed) {
    std::fprintf(stderr, "fastdds_pingpong: no answer within 15 s\n");
    code = 1;
  }
  e.reader->set_listener(nullptr);
  close(e);
  if (code != 0) return code;
  std::sort(round_trips_us.begin(), round_trips_us.end());
  std::printf("p50_us=%.3f p90_us=%.3f n=%zu\n", round_trips_us[round_trips_us.size() / 2],
              round_trips_us[round_trips_us.size() * 9 / 10], round_trips_us.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--help") {
    std::printf("usage: fastdds_pingpong pong DOMAIN [MAX_SECONDS [waitset|listener]]\n"
                "       fastdds_pingpong ping DOMAIN RATE_HZ COUNT [waitset|listener]\n"
                "fg/nmpc/request -> fg/nmpc/solution through Fast DDS's DDS API alone (the vendor's own\n"
                "round trip for fgnmpc's messages and QoS); ping prints the p50 and p90 of COUNT round trips.\n"
                "waitset (the default): each side waits as the API's Reader::wait does; listener: each side\n"
                "takes on the delivering thread, and pong answers from there, as the services do.\n");
    return 0;
  }
  if (argc < 3) return usage("too few arguments");
  const std::string role = argv[1];
  long domain = 0, a = 0, b = 0;
  Delivery delivery = Delivery::kWaitset;
  if (!whole(argv[2], 0, 232, &domain)) return usage("DOMAIN must be 0..232");
  try {
    if (role == "pong") {
      if (argc > 5 || (argc >= 4 && !whole(argv[3], 1, 3600, &a))) return usage("MAX_SECONDS must be 1..3600");
      if (argc == 5 && !delivery_named(argv[4], &delivery)) return usage("DELIVERY must be waitset or listener");
      return pong(domain, argc >= 4 ? a : 300, delivery);
    }
    if (role == "ping") {
      if (argc < 5 || argc > 6 || !whole(argv[3], 0, 100000, &a) || !whole(argv[4], 1, 1000000, &b))
        return usage("ping needs RATE_HZ (0..100000) and COUNT (1..1000000)");
      if (argc == 6 && !delivery_named(argv[5], &delivery)) return usage("DELIVERY must be waitset or listener");
      return ping(domain, a, b, delivery);
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fastdds_pingpong: %s\n", error.what());
    return 1;
  }
  return usage("the role must be ping or pong");
}
