// Request -> reply round trip through the vendor-neutral API: a requester writes fg/nmpc/request
// (N = 5, planar quadrotor sizes), an echo thread on another participant answers each request with
// fg/nmpc/solution of the same seq, the requester waits for it. One case per vendor pair
// (requester vendor / echo vendor). Run it confined to loopback: bench/dds/run_dds_bench.sh.
#include "common/dds/participant.h"

#include <benchmark/benchmark.h>

#include <atomic>
#include <thread>

namespace fg::dds {
namespace {

using std::chrono::milliseconds;

constexpr int kHorizon = 5;
constexpr int kStateDim = 6;
constexpr int kInputDim = 2;
constexpr int kBenchDomain = 200;  // + pair index; tests use domains below 200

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

// Answers every request with a solution of the same seq until stopped.
class Echo {
 public:
  Echo(Vendor vendor, int domain_id) {
    ParticipantConfig config;
    config.vendor = vendor;
    config.domain_id = domain_id;
    config.name = "bench-echo";
    participant_ = Participant::create(config);
    requests_ = participant_->reader<NmpcRequest>(topics::kNmpcRequest, QosProfile::kRequestReply);
    solutions_ = participant_->writer<NmpcSolution>(topics::kNmpcSolution, QosProfile::kRequestReply);
    thread_ = std::thread([this] { run(); });
  }
  ~Echo() {
    stop_ = true;
    thread_.join();
  }
  Echo(const Echo&) = delete;
  Echo& operator=(const Echo&) = delete;

 private:
  void run() {
    NmpcRequest request;
    NmpcSolution solution;
    solution.vehicle_id = "bench";
    solution.status = SolverStatus::kConverged;
    solution.solved = true;
    solution.horizon = kHorizon;
    solution.state_dim = kStateDim;
    solution.input_dim = kInputDim;
    while (!stop_) {
      if (!requests_->take_within(request, milliseconds(50))) continue;
      solution.seq = request.seq;
      solution.states = request.warm_states;
      solution.inputs = request.warm_inputs;
      solutions_->write(solution);
    }
  }

  std::unique_ptr<Participant> participant_;
  std::unique_ptr<Reader<NmpcRequest>> requests_;
  std::unique_ptr<Writer<NmpcSolution>> solutions_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

void BM_RequestReply(benchmark::State& state) {
  const auto requester_vendor = static_cast<Vendor>(state.range(0));
  const auto echo_vendor = static_cast<Vendor>(state.range(1));
  const int domain_id = kBenchDomain + static_cast<int>(state.range(0)) * 2 + static_cast<int>(state.range(1));
  state.SetLabel(std::string(vendor_name(requester_vendor)) + "->" + vendor_name(echo_vendor));
  try {
    Echo echo(echo_vendor, domain_id);
    ParticipantConfig config;
    config.vendor = requester_vendor;
    config.domain_id = domain_id;
    config.name = "bench-requester";
    auto participant = Participant::create(config);
    auto solutions = participant->reader<NmpcSolution>(topics::kNmpcSolution, QosProfile::kRequestReply);
    auto requests = participant->writer<NmpcRequest>(topics::kNmpcRequest, QosProfile::kRequestReply);
    if (!requests->wait_for_readers(1, std::chrono::seconds(15)) ||
        !solutions->wait_for_writers(1, std::chrono::seconds(15))) {
      state.SkipWithError("the echo participant was not discovered within 15 s");
      return;
    }
    NmpcRequest request = request_sample();
    NmpcSolution reply;
    for (auto _ : state) {
      ++request.seq;
      requests->write(request);
      bool answered = false;
      while (solutions->take_within(reply, std::chrono::seconds(2))) {
        if (reply.seq == request.seq) {
          answered = true;
          break;
        }
      }
      if (!answered) {
        state.SkipWithError("no reply within 2 s");
        break;
      }
    }
  } catch (const DdsError& e) {
    state.SkipWithError(e.what());
  }
}

constexpr int kCyclone = static_cast<int>(Vendor::kCycloneDds);
constexpr int kFast = static_cast<int>(Vendor::kFastDds);

BENCHMARK(BM_RequestReply)
    ->ArgNames({"requester", "echo"})
    ->Args({kCyclone, kCyclone})
    ->Args({kFast, kFast})
    ->Args({kCyclone, kFast})
    ->Args({kFast, kCyclone})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fg::dds
