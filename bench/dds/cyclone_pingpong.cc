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
#include "bench/dds/round_trip.h"
#include "common/dds/cyclonedds/cyclone_domain.h"
#include "common/dds/cyclonedds/cyclone_types.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <thread>
#include <vector>

namespace {

using fg::bench_dds::Clock;
using fg::bench_dds::Command;
using fg::bench_dds::Delivery;

constexpr const char* kTool = "cyclone_pingpong";
constexpr const char* kAbout =
    "fg/nmpc/request -> fg/nmpc/solution through Cyclone DDS's C API alone (the vendor's own\n"
    "round trip for fgnmpc's messages and QoS); ping prints the p50 and p90 of COUNT round trips.\n"
    "waitset (the default): each side waits as the API's Reader::wait does; listener: each side\n"
    "takes on the delivering thread, and pong answers from there, as the services do.\n";

// The request/reply profile of common/dds/qos.h, policy by policy; `listener` (may be null) on the
// reader, which then has no waitset. Deleted with what it contains when it goes.
class Endpoints {
 public:
  Endpoints(long domain, bool ping, const dds_listener_t* listener) {
    // fgnmpc's built-in loopback-only configuration, as every participant of ours has by default.
    if (dds_create_domain(static_cast<dds_domainid_t>(domain), fg::dds::cyclone::kLoopbackConfig) < 0) return;
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
    if (participant_ < 0) return;
    const dds_entity_t requests =
        dds_create_topic(participant_, &fg_msg_NmpcRequest_desc, "fg/nmpc/request", nullptr, nullptr);
    const dds_entity_t solutions =
        dds_create_topic(participant_, &fg_msg_NmpcSolution_desc, "fg/nmpc/solution", nullptr, nullptr);
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(500));
    dds_qset_resource_limits(qos, 64, 64, 1);
    writer = dds_create_writer(participant_, ping ? requests : solutions, qos, nullptr);
    reader = dds_create_reader(participant_, ping ? solutions : requests, qos, listener);
    dds_delete_qos(qos);
    if (listener == nullptr && reader > 0) {
      waitset = dds_create_waitset(participant_);
      dds_waitset_attach(waitset, dds_create_readcondition(reader, DDS_ANY_STATE), 0);
    }
  }
  ~Endpoints() {
    if (participant_ > 0) dds_delete(participant_);
  }
  Endpoints(const Endpoints&) = delete;
  Endpoints& operator=(const Endpoints&) = delete;

  bool ok() const { return participant_ > 0 && reader > 0 && writer > 0; }
  dds_entity_t reader = 0, writer = 0, waitset = 0;

 private:
  dds_entity_t participant_ = 0;
};

// Exit code 1: the run could not start (the arguments were fine).
int unavailable() {
  std::fprintf(stderr, "%s: could not create the DDS entities\n", kTool);
  return 1;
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

// ping's listener: every answer's seq to the clock, on the thread that delivered it.
void on_answers(dds_entity_t reader, void* clock) {
  take_all<fg_msg_NmpcSolution>(reader, [&](const fg_msg_NmpcSolution& solution) {
    static_cast<fg::bench_dds::AnswerClock*>(clock)->taken(solution.seq);
  });
}

// A listener calling `callback` with `arg` on data available; null for waitset delivery.
dds_listener_t* data_listener(Delivery delivery, void (*callback)(dds_entity_t, void*), void* arg) {
  if (delivery != Delivery::kListener) return nullptr;
  dds_listener_t* listener = dds_create_listener(arg);
  dds_lset_data_available(listener, callback);
  return listener;
}

int pong(const Command& command) {
  const auto until = Clock::now() + std::chrono::seconds(command.max_seconds);
  Answerer answerer;
  dds_listener_t* listener = data_listener(command.delivery, &Answerer::on_data_available, &answerer);
  const Endpoints e(command.domain, false, listener);
  if (listener != nullptr) dds_delete_listener(listener);
  if (!e.ok()) return unavailable();
  answerer.writer = e.writer;
  while (Clock::now() < until) {
    if (command.delivery == Delivery::kListener) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    dds_waitset_wait(e.waitset, nullptr, 0, DDS_MSECS(50));
    take_all<fg_msg_NmpcRequest>(e.reader, [&](const fg_msg_NmpcRequest& request) { answer(e.writer, request); });
  }
  return 0;
}

int ping(const Command& command) {
  fg::bench_dds::AnswerClock clock;
  dds_listener_t* listener = data_listener(command.delivery, &on_answers, &clock);
  const Endpoints e(command.domain, true, listener);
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
    clock.expect(request.seq);
    const auto sent = Clock::now();
    dds_write(e.writer, &request);
    return sent;
  };
  const auto answered = [&](std::chrono::nanoseconds timeout) -> std::optional<Clock::time_point> {
    if (command.delivery == Delivery::kListener) return clock.wait(timeout);
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until) {
      bool ours = false;
      take_all<fg_msg_NmpcSolution>(e.reader,
                                    [&](const fg_msg_NmpcSolution& s) { ours = ours || s.seq == request.seq; });
      if (ours) return Clock::now();
      dds_waitset_wait(e.waitset, nullptr, 0, DDS_MSECS(100));
    }
    return std::nullopt;
  };
  return fg::bench_dds::measure_round_trips(kTool, command.rate_hz, command.count, send, answered);
}

}  // namespace

int main(int argc, char** argv) { return fg::bench_dds::run_tool(kTool, kAbout, argc, argv, &ping, &pong); }
