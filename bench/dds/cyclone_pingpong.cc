// The vendor's own round trip for fgnmpc's messages: fg/nmpc/request -> fg/nmpc/solution through
// Cyclone DDS's C API directly, with idlc's C types of idl/fg_msgs.idl and the QoS of the
// request/reply profile (common/dds/qos.h: reliable, volatile, keep last 1, automatic liveliness
// with a 500 ms lease). DELIVERY waitset (the default): a waitset on a read condition on each side,
// as common/dds/cyclonedds's Reader::wait does; what dds_roundtrip_bench measures through the API,
// less the API (run_dds_bench.sh sets the two side by side). DELIVERY listener: each side takes in
// its data-available listener, on the thread that delivers the sample, and pong answers from there,
// as the services do (ReaderOptions::on_data_available): a hop of the vendor's own with no
// hand-over to a thread of ours. Bounded: pong stops after MAX_SECONDS, ping after COUNT round trips.
//   cyclone_pingpong pong DOMAIN [MAX_SECONDS [DELIVERY]]
//   cyclone_pingpong ping DOMAIN RATE_HZ COUNT [DELIVERY]    (RATE_HZ 0: back to back)
#include "common/dds/cyclonedds/cyclone_domain.h"
#include "common/dds/cyclonedds/cyclone_types.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

enum class Delivery { kWaitset, kListener };

int usage(const char* why) {
  std::fprintf(stderr,
               "cyclone_pingpong: %s\nusage: cyclone_pingpong pong DOMAIN [MAX_SECONDS [waitset|listener]]\n"
               "       cyclone_pingpong ping DOMAIN RATE_HZ COUNT [waitset|listener]\n",
               why);
  return 2;
}

// Exit code 1: the run could not start (the arguments were fine).
int unavailable() {
  std::fprintf(stderr, "%s: could not create the DDS entities\n", "cyclone_pingpong");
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

struct Endpoints {
  dds_entity_t participant = 0, reader = 0, writer = 0, waitset = 0;
  bool ok() const { return participant > 0 && reader > 0 && writer > 0; }
};

// The request/reply profile of common/dds/qos.h, policy by policy; `listener` (may be null) on the
// reader, which then has no waitset.
Endpoints open(long domain, bool ping, const dds_listener_t* listener) {
  Endpoints e;
  // fgnmpc's built-in loopback-only configuration, as every participant of ours has by default.
  if (dds_create_domain(static_cast<dds_domainid_t>(domain), fg::dds::cyclone::kLoopbackConfig) < 0) return e;
  e.participant = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  if (e.participant < 0) return e;
  const dds_entity_t requests = dds_create_topic(e.participant, &fg_msg_NmpcRequest_desc, "fg/nmpc/request", nullptr, nullptr);
  const dds_entity_t solutions =
      dds_create_topic(e.participant, &fg_msg_NmpcSolution_desc, "fg/nmpc/solution", nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(500));
  dds_qset_resource_limits(qos, 64, 64, 1);
  e.writer = dds_create_writer(e.participant, ping ? requests : solutions, qos, nullptr);
  e.reader = dds_create_reader(e.participant, ping ? solutions : requests, qos, listener);
  dds_delete_qos(qos);
  if (listener == nullptr) {
    e.waitset = dds_create_waitset(e.participant);
    dds_waitset_attach(e.waitset, dds_create_readcondition(e.reader, DDS_ANY_STATE), 0);
  }
  return e;
}

void answer(dds_entity_t writer, const fg_msg_NmpcRequest& request) {
  fg_msg_NmpcSolution solution{};
  std::strcpy(solution.vehicle_id, request.vehicle_id);
  solution.seq = request.seq;
  solution.solved = true;
  solution.horizon = request.horizon;
  solution.state_dim = request.state_dim;
  solution.input_dim = request.input_dim;
  solution.states = request.warm_states;
  solution.inputs = request.warm_inputs;
  dds_write(writer, &solution);
}

// Takes what `reader` holds, one sample at a time, handing each valid one to `use`.
template <class Sample, class Use>
void take_all(dds_entity_t reader, Use use) {
  void* samples[1] = {nullptr};
  dds_sample_info_t info[1];
  for (;;) {
    samples[0] = nullptr;
    const dds_return_t n = dds_take(reader, samples, info, 1, 1);
    if (n <= 0) return;
    if (info[0].valid_data) use(*static_cast<const Sample*>(samples[0]));
    dds_return_loan(reader, samples, n);
  }
}

// pong's listener: every request taken and answered on the thread that delivers it (from the
// moment it is given its writer; ping writes again until answered).
struct Answerer {
  std::atomic<dds_entity_t> writer{0};
  static void on_data_available(dds_entity_t reader, void* self) {
    const dds_entity_t writer = static_cast<Answerer*>(self)->writer.load();
    take_all<fg_msg_NmpcRequest>(reader, [&](const fg_msg_NmpcRequest& request) {
      if (writer > 0) answer(writer, request);
    });
  }
};

// ping's listener: the time the answer awaited was taken, on the thread that delivered it.
class Arrivals {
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
  static void on_data_available(dds_entity_t reader, void* self) {
    auto* arrivals = static_cast<Arrivals*>(self);
    take_all<fg_msg_NmpcSolution>(reader, [&](const fg_msg_NmpcSolution& solution) {
      const auto now = Clock::now();
      const std::lock_guard<std::mutex> lock(arrivals->mutex_);
      if (solution.seq != arrivals->awaited_) return;
      arrivals->arrived_ = now;
      arrivals->changed_.notify_one();
    });
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::int64_t awaited_ = -1;
  std::optional<Clock::time_point> arrived_;
};

int pong(long domain, long max_seconds, Delivery delivery) {
  const auto until = Clock::now() + std::chrono::seconds(max_seconds);
  Answerer answerer;
  dds_listener_t* listener = nullptr;
  if (delivery == Delivery::kListener) {
    listener = dds_create_listener(&answerer);
    dds_lset_data_available(listener, &Answerer::on_data_available);
  }
  const Endpoints e = open(domain, false, listener);
  if (listener != nullptr) dds_delete_listener(listener);
  if (!e.ok()) return unavailable();
  answerer.writer = e.writer;
  while (Clock::now() < until) {
    if (delivery == Delivery::kListener) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    dds_waitset_wait(e.waitset, nullptr, 0, DDS_MSECS(50));
    take_all<fg_msg_NmpcRequest>(e.reader, [&](const fg_msg_NmpcRequest& request) { answer(e.writer, request); });
  }
  dds_delete(e.participant);
  return 0;
}

// The time the answer to `seq` came; none after `timeout` without it.
std::optional<Clock::time_point> answered(const Endpoints& e, Arrivals* arrivals, std::int64_t seq,
                                          std::chrono::milliseconds timeout) {
  if (arrivals != nullptr) return arrivals->wait(timeout);
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    bool ours = false;
    take_all<fg_msg_NmpcSolution>(e.reader, [&](const fg_msg_NmpcSolution& solution) { ours |= solution.seq == seq; });
    if (ours) return Clock::now();
    dds_waitset_wait(e.waitset, nullptr, 0, DDS_MSECS(100));
  }
  return std::nullopt;
}

int ping(long domain, long rate_hz, long count, Delivery delivery) {
  Arrivals arrivals;
  Arrivals* listened = delivery == Delivery::kListener ? &arrivals : nullptr;
  dds_listener_t* listener = nullptr;
  if (listened != nullptr) {
    listener = dds_create_listener(listened);
    dds_lset_data_available(listener, &Arrivals::on_data_available);
  }
  const Endpoints e = open(domain, true, listener);
  if (listener != nullptr) dds_delete_listener(listener);
  if (!e.ok()) return unavailable();
  // The sizes of dds_roundtrip_bench's request: N = 5, 6 states, 2 inputs.
  std::vector<double> x(6, 0.5), warm_states(36, 0.25), warm_inputs(10, 0.125);
  fg_msg_NmpcRequest request{};
  std::strcpy(request.vehicle_id, "bench");
  request.horizon = 5;
  request.state_dim = 6;
  request.input_dim = 2;
  request.x = {static_cast<uint32_t>(x.size()), static_cast<uint32_t>(x.size()), x.data(), false};
  request.warm_states = {static_cast<uint32_t>(warm_states.size()), static_cast<uint32_t>(warm_states.size()),
                         warm_states.data(), false};
  request.warm_inputs = {static_cast<uint32_t>(warm_inputs.size()), static_cast<uint32_t>(warm_inputs.size()),
                         warm_inputs.data(), false};
  request.deadline_s = 0.05;
  const auto send = [&] {
    ++request.seq;
    arrivals.expect(request.seq);
    const auto sent = Clock::now();
    dds_write(e.writer, &request);
    return sent;
  };
  // Written again until answered: a volatile sample before the match completes is lost.
  bool warmed = false;
  for (int attempt = 0; attempt < 150 && !warmed; ++attempt) {
    send();
    warmed = answered(e, listened, request.seq, std::chrono::milliseconds(100)).has_value();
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
    const auto arrived = answered(e, listened, request.seq, std::chrono::seconds(2));
    if (!arrived) {
      std::fprintf(stderr, "cyclone_pingpong: no answer to %lld within 2 s\n", static_cast<long long>(request.seq));
      code = 1;
      break;
    }
    round_trips_us.push_back(std::chrono::duration<double, std::micro>(*arrived - sent).count());
  }
  if (!warmed) {
    std::fprintf(stderr, "cyclone_pingpong: no answer within 15 s\n");
    code = 1;
  }
  dds_delete(e.participant);
  if (code != 0) return code;
  std::sort(round_trips_us.begin(), round_trips_us.end());
  std::printf("p50_us=%.3f p90_us=%.3f n=%zu\n", round_trips_us[round_trips_us.size() / 2],
              round_trips_us[round_trips_us.size() * 9 / 10], round_trips_us.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--help") {
    std::printf("usage: cyclone_pingpong pong DOMAIN [MAX_SECONDS [waitset|listener]]\n"
                "       cyclone_pingpong ping DOMAIN RATE_HZ COUNT [waitset|listener]\n"
                "fg/nmpc/request -> fg/nmpc/solution through Cyclone DDS's C API alone (the vendor's own\n"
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
  return usage("the role must be ping or pong");
}
