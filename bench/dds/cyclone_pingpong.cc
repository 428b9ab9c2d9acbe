// The vendor's own round trip for fgnmpc's messages: fg/nmpc/request -> fg/nmpc/solution through
// Cyclone DDS's C API directly, with idlc's C types of idl/fg_msgs.idl and the QoS of the
// request/reply profile (common/dds/qos.h: reliable, volatile, keep last 1, automatic liveliness
// with a 500 ms lease), a waitset on a read condition on each side, as common/dds/cyclonedds does.
// What dds_roundtrip_bench measures through the API, less the API: run_dds_bench.sh sets the two
// side by side. Bounded: pong stops after MAX_SECONDS, ping after COUNT round trips.
//   cyclone_pingpong pong DOMAIN [MAX_SECONDS]
//   cyclone_pingpong ping DOMAIN RATE_HZ COUNT       (RATE_HZ 0: back to back)
#include "common/dds/cyclonedds/cyclone_domain.h"
#include "common/dds/cyclonedds/cyclone_types.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

int usage(const char* why) {
  std::fprintf(stderr,
               "cyclone_pingpong: %s\nusage: cyclone_pingpong pong DOMAIN [MAX_SECONDS]\n"
               "       cyclone_pingpong ping DOMAIN RATE_HZ COUNT\n",
               why);
  return 2;
}

bool whole(const char* text, long low, long high, long* value) {
  char* end = nullptr;
  *value = std::strtol(text, &end, 10);
  return *text != '\0' && *end == '\0' && *value >= low && *value <= high;
}

struct Endpoints {
  dds_entity_t participant = 0, reader = 0, writer = 0, waitset = 0;
};

// The request/reply profile of common/dds/qos.h, policy by policy.
Endpoints open(long domain, bool ping) {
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
  e.reader = dds_create_reader(e.participant, ping ? solutions : requests, qos, nullptr);
  e.writer = dds_create_writer(e.participant, ping ? requests : solutions, qos, nullptr);
  dds_delete_qos(qos);
  e.waitset = dds_create_waitset(e.participant);
  dds_waitset_attach(e.waitset, dds_create_readcondition(e.reader, DDS_ANY_STATE), 0);
  return e;
}

int pong(const Endpoints& e, long max_seconds) {
  const auto until = Clock::now() + std::chrono::seconds(max_seconds);
  void* samples[1] = {nullptr};
  dds_sample_info_t info[1];
  while (Clock::now() < until) {
    dds_waitset_wait(e.waitset, nullptr, 0, DDS_MSECS(50));
    samples[0] = nullptr;
    const dds_return_t n = dds_take(e.reader, samples, info, 1, 1);
    if (n <= 0) continue;
    if (info[0].valid_data) {
      const auto* request = static_cast<const fg_msg_NmpcRequest*>(samples[0]);
      fg_msg_NmpcSolution answer{};
      std::strcpy(answer.vehicle_id, request->vehicle_id);
      answer.seq = request->seq;
      answer.solved = true;
      answer.horizon = request->horizon;
      answer.state_dim = request->state_dim;
      answer.input_dim = request->input_dim;
      answer.states = request->warm_states;
      answer.inputs = request->warm_inputs;
      dds_write(e.writer, &answer);
    }
    dds_return_loan(e.reader, samples, n);
  }
  return 0;
}

// Waits for the answer to `seq`; false after 2 s without it.
bool answered(const Endpoints& e, std::int64_t seq) {
  void* samples[1] = {nullptr};
  dds_sample_info_t info[1];
  const auto until = Clock::now() + std::chrono::seconds(2);
  while (Clock::now() < until) {
    samples[0] = nullptr;
    const dds_return_t n = dds_take(e.reader, samples, info, 1, 1);
    if (n > 0) {
      const bool ours = info[0].valid_data && static_cast<const fg_msg_NmpcSolution*>(samples[0])->seq == seq;
      dds_return_loan(e.reader, samples, n);
      if (ours) return true;
      continue;
    }
    dds_waitset_wait(e.waitset, nullptr, 0, DDS_MSECS(100));
  }
  return false;
}

int ping(const Endpoints& e, long rate_hz, long count) {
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
  // Written again until answered: a volatile sample before the match completes is lost.
  bool warmed = false;
  for (int attempt = 0; attempt < 150 && !warmed; ++attempt) {
    dds_write(e.writer, &request);
    warmed = answered(e, request.seq);
  }
  if (!warmed) {
    std::fprintf(stderr, "cyclone_pingpong: no answer within 15 s\n");
    return 1;
  }
  std::vector<double> round_trips_us;
  const auto period = rate_hz > 0 ? std::chrono::nanoseconds(1000000000L / rate_hz) : std::chrono::nanoseconds(0);
  auto next = Clock::now();
  for (long i = 0; i < count; ++i) {
    if (rate_hz > 0) {
      next += period;
      std::this_thread::sleep_until(next);
    }
    const auto sent = Clock::now();
    ++request.seq;
    dds_write(e.writer, &request);
    if (!answered(e, request.seq)) {
      std::fprintf(stderr, "cyclone_pingpong: no answer to %lld within 2 s\n", static_cast<long long>(request.seq));
      return 1;
    }
    round_trips_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - sent).count());
  }
  std::sort(round_trips_us.begin(), round_trips_us.end());
  std::printf("p50_us=%.3f p90_us=%.3f n=%zu\n", round_trips_us[round_trips_us.size() / 2],
              round_trips_us[round_trips_us.size() * 9 / 10], round_trips_us.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--help") {
    std::printf("usage: cyclone_pingpong pong DOMAIN [MAX_SECONDS]\n"
                "       cyclone_pingpong ping DOMAIN RATE_HZ COUNT\n"
                "fg/nmpc/request -> fg/nmpc/solution through Cyclone DDS's C API alone (the vendor's own\n"
                "round trip for fgnmpc's messages and QoS); ping prints the p50 and p90 of COUNT round trips.\n");
    return 0;
  }
  if (argc < 3) return usage("too few arguments");
  const std::string role = argv[1];
  long domain = 0, a = 0, b = 0;
  if (!whole(argv[2], 0, 232, &domain)) return usage("DOMAIN must be 0..232");
  if (role == "pong") {
    if (argc > 4 || (argc == 4 && !whole(argv[3], 1, 3600, &a))) return usage("MAX_SECONDS must be 1..3600");
    const Endpoints e = open(domain, false);
    if (e.participant <= 0 || e.reader <= 0 || e.writer <= 0) return usage("could not create the DDS entities");
    return pong(e, argc == 4 ? a : 300);
  }
  if (role == "ping") {
    if (argc != 5 || !whole(argv[3], 0, 100000, &a) || !whole(argv[4], 1, 1000000, &b))
      return usage("ping needs RATE_HZ (0..100000) and COUNT (1..1000000)");
    const Endpoints e = open(domain, true);
    if (e.participant <= 0 || e.reader <= 0 || e.writer <= 0) return usage("could not create the DDS entities");
    return ping(e, a, b);
  }
  return usage("the role must be ping or pong");
}
