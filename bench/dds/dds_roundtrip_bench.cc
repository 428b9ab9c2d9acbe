// Request -> reply round trip through the vendor-neutral API, between two processes as ddsperf's
// ping and pong are: the benchmark writes fg/nmpc/request (N = 5, planar quadrotor sizes), the
// dds_echo process beside it answers with fg/nmpc/solution of the same seq, the benchmark waits for
// it. One case per vendor pair (requester / echo) and pace: back to back, 1 kHz (about the rate of
// a lockstep run's hops) and 50 Hz (a hop every 20 ms, as in real time), where waking a sleeping
// thread dominates. Delivery: each side waits for its samples (Reader::take_within), or, for the
// same-vendor pairs, each side takes them in ReaderOptions::on_data_available and the echo answers
// from there, as the services do. Each case reports the p50 and p90 of its round trips. Run it
// confined to loopback, beside ddsperf and the vendors' own APIs at the same paces:
// bench/dds/run_dds_bench.sh.
#include "bench/dds/round_trip.h"
#include "common/dds/participant.h"

#include <benchmark/benchmark.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <optional>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fg::dds {
namespace {

using bench_dds::Clock;

constexpr int kHorizon = 5;
constexpr int kStateDim = 6;
constexpr int kInputDim = 2;
constexpr int kBenchDomain = 200;  // + case index; tests use domains below 200

NmpcRequest request_sample() {
  NmpcRequest r;
  r.vehicle_id = "bench";
  r.horizon = kHorizon;
  r.state_dim = kStateDim;
  r.input_dim = kInputDim;
  r.x.assign(kStateDim, 0.5);
  r.warm_states.assign((kHorizon + 1) * kStateDim, 0.25);
  r.warm_inputs.assign(kHorizon * kInputDim, 0.125);
  r.deadline_s = 0.05;
  return r;
}

// dds_echo, from the folder of this binary, for the life of one case.
class EchoProcess {
 public:
  EchoProcess(Vendor vendor, int domain_id, bool listener) {
    std::string self(4096, '\0');
    const ssize_t n = ::readlink("/proc/self/exe", self.data(), self.size());
    self.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    std::string path = self.substr(0, self.rfind('/') + 1) + "dds_echo";
    std::string vendor_arg = vendor_name(vendor), domain_arg = std::to_string(domain_id), limit_arg = "120",
                delivery_arg = listener ? "listener" : "waitset";
    char* argv[] = {path.data(), vendor_arg.data(), domain_arg.data(), limit_arg.data(), delivery_arg.data(), nullptr};
    if (::posix_spawn(&pid_, path.c_str(), nullptr, nullptr, argv, environ) != 0) {
      pid_ = -1;
      throw DdsError("could not start " + path);
    }
  }
  ~EchoProcess() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  EchoProcess(const EchoProcess&) = delete;
  EchoProcess& operator=(const EchoProcess&) = delete;

 private:
  pid_t pid_ = -1;
};

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

void BM_RequestReply(benchmark::State& state) {
  const auto requester_vendor = static_cast<Vendor>(state.range(0));
  const auto echo_vendor = static_cast<Vendor>(state.range(1));
  const int rate_hz = static_cast<int>(state.range(2));
  const bool listener = state.range(3) != 0;
  static int cases = 0;
  const int domain_id = kBenchDomain + cases++;
  state.SetLabel(std::string(vendor_name(requester_vendor)) + "->" + vendor_name(echo_vendor) +
                 (rate_hz > 0 ? " at " + std::to_string(rate_hz) + " Hz" : " back to back") +
                 (listener ? ", listener" : ""));
  try {
    EchoProcess echo(echo_vendor, domain_id, listener);
    ParticipantConfig config;
    config.vendor = requester_vendor;
    config.domain_id = domain_id;
    config.name = "bench-requester";
    auto participant = Participant::create(config);
    bench_dds::AnswerClock clock;
    std::atomic<Reader<NmpcSolution>*> listened{nullptr};  // null until the reader is made
    ReaderOptions options;
    if (listener) {
      options.on_data_available = [&] {
        NmpcSolution reply;
        for (Reader<NmpcSolution>* reader = listened.load(); reader != nullptr && reader->take(reply);)
          clock.taken(reply.seq);
      };
    }
    auto solutions = participant->reader<NmpcSolution>(topics::kNmpcSolution, QosProfile::kRequestReply, {}, options);
    auto requests = participant->writer<NmpcRequest>(topics::kNmpcRequest, QosProfile::kRequestReply);
    if (!requests->wait_for_readers(1, std::chrono::seconds(15)) ||
        !solutions->wait_for_writers(1, std::chrono::seconds(15))) {
      state.SkipWithError("the echo process was not discovered within 15 s");
      return;
    }
    if (listener) listened = solutions.get();
    NmpcRequest request = request_sample();
    // Writes the next request; the time it was sent.
    const auto send = [&] {
      ++request.seq;
      clock.expect(request.seq);
      const auto sent = Clock::now();
      requests->write(request);
      return sent;
    };
    // The time the reply to the last request came, none after `timeout`.
    const auto answered = [&](std::chrono::nanoseconds timeout) -> std::optional<Clock::time_point> {
      if (listener) return clock.wait(timeout);
      NmpcSolution reply;
      while (solutions->take_within(reply, timeout)) {
        if (reply.seq == request.seq) return Clock::now();
      }
      return std::nullopt;
    };
    // Volatile request/reply: across vendors the two sides match at different times, so the first
    // request is written again until it is answered, as the governor does.
    if (!bench_dds::warm_up(send, answered)) {
      state.SkipWithError("the echo process did not answer within 15 s");
      listened = nullptr;
      return;
    }
    std::vector<double> round_trips_us;
    bench_dds::Pacer pacer(rate_hz);
    for (auto _ : state) {
      pacer.wait();
      const auto sent = send();
      const auto arrived = answered(std::chrono::seconds(2));
      if (!arrived) {
        state.SkipWithError("no reply within 2 s");
        break;
      }
      const double seconds = std::chrono::duration<double>(*arrived - sent).count();
      state.SetIterationTime(seconds);
      round_trips_us.push_back(seconds * 1e6);
    }
    listened = nullptr;
    state.counters["p50_us"] = percentile(round_trips_us, 0.5);
    state.counters["p90_us"] = percentile(round_trips_us, 0.9);
  } catch (const std::exception& e) {  // the echo process is stopped on the way out
    state.SkipWithError(e.what());
  }
}

constexpr int kCyclone = static_cast<int>(Vendor::kCycloneDds);
constexpr int kFast = static_cast<int>(Vendor::kFastDds);

// Every pair waiting for its samples, then the same-vendor pairs with listener delivery.
void vendor_pairs(benchmark::internal::Benchmark* b, int rate_hz) {
  for (const auto& [requester, echo] :
       {std::pair{kCyclone, kCyclone}, {kFast, kFast}, {kCyclone, kFast}, {kFast, kCyclone}})
    b->Args({requester, echo, rate_hz, 0});
  for (const int vendor : {kCyclone, kFast}) b->Args({vendor, vendor, rate_hz, 1});
}

BENCHMARK(BM_RequestReply)
    ->Name("BM_RequestReply/back_to_back")
    ->ArgNames({"requester", "echo", "hz", "listener"})
    ->Apply([](benchmark::internal::Benchmark* b) { vendor_pairs(b, 0); })
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

// Two seconds of round trips at 1 kHz, five at 50 Hz.
BENCHMARK(BM_RequestReply)
    ->Name("BM_RequestReply/paced_1kHz")
    ->ArgNames({"requester", "echo", "hz", "listener"})
    ->Apply([](benchmark::internal::Benchmark* b) { vendor_pairs(b, 1000); })
    ->Iterations(2000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_RequestReply)
    ->Name("BM_RequestReply/paced_50Hz")
    ->ArgNames({"requester", "echo", "hz", "listener"})
    ->Apply([](benchmark::internal::Benchmark* b) { vendor_pairs(b, 50); })
    ->Iterations(250)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fg::dds
