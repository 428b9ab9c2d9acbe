// The answering end of dds_roundtrip_bench, in a process of its own as ddsperf's pong is: every
// fg/nmpc/request is answered with an fg/nmpc/solution of the same seq and the request's
// trajectories, from a loop that waits for requests (waitset, the default) or on the thread that
// delivers them (listener: ReaderOptions::on_data_available, as the services answer). Bounded: it
// stops on SIGTERM/SIGINT or after MAX_SECONDS (default 300).
//   dds_echo cyclonedds|fastdds DOMAIN [MAX_SECONDS [waitset|listener]]
#include "common/dds/participant.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

std::atomic<bool> stop{false};
void on_signal(int) { stop = true; }

int usage(const char* why) {
  std::fprintf(stderr, "dds_echo: %s\nusage: dds_echo cyclonedds|fastdds DOMAIN [MAX_SECONDS [waitset|listener]]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace fg::dds;
  if (argc >= 2 && std::string(argv[1]) == "--help") {
    std::printf(
        "usage: dds_echo cyclonedds|fastdds DOMAIN [MAX_SECONDS [waitset|listener]]\n"
        "Answers every fg/nmpc/request with an fg/nmpc/solution of the same seq (the far end of\n"
        "dds_roundtrip_bench), from a loop that waits for requests (waitset) or on the thread that\n"
        "delivers them (listener). Stops on SIGTERM or after MAX_SECONDS (default 300).\n");
    return 0;
  }
  if (argc < 3 || argc > 5) return usage("wrong number of arguments");
  const auto vendor = parse_vendor(argv[1]);
  if (!vendor) return usage("unknown vendor");
  char* end = nullptr;
  const long domain = std::strtol(argv[2], &end, 10);
  if (*end != '\0' || domain < 0 || domain > 232) return usage("DOMAIN must be 0..232");
  const long max_seconds = argc >= 4 ? std::strtol(argv[3], &end, 10) : 300;
  if (argc >= 4 && (*end != '\0' || max_seconds <= 0)) return usage("MAX_SECONDS must be a positive integer");
  const std::string delivery = argc == 5 ? argv[4] : "waitset";
  if (delivery != "waitset" && delivery != "listener") return usage("the delivery must be waitset or listener");
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    ParticipantConfig config;
    config.vendor = *vendor;
    config.domain_id = static_cast<int>(domain);
    config.name = "bench-echo";
    auto participant = Participant::create(config);
    auto solutions = participant->writer<NmpcSolution>(topics::kNmpcSolution, QosProfile::kRequestReply);
    NmpcSolution solution;
    solution.vehicle_id = "bench";
    solution.status = SolverStatus::kConverged;
    solution.solved = true;
    const auto answer = [&](const NmpcRequest& request) {
      solution.seq = request.seq;
      solution.horizon = request.horizon;
      solution.state_dim = request.state_dim;
      solution.input_dim = request.input_dim;
      solution.states = request.warm_states;
      solution.inputs = request.warm_inputs;
      solutions->write(solution);
    };
    std::atomic<Reader<NmpcRequest>*> listened{nullptr};
    ReaderOptions options;
    if (delivery == "listener") {
      options.on_data_available = [&] {  // null until the reader is made: the requester writes again
        Reader<NmpcRequest>* reader = listened.load();
        NmpcRequest request;
        while (reader != nullptr && reader->take(request)) answer(request);
      };
    }
    auto requests = participant->reader<NmpcRequest>(topics::kNmpcRequest, QosProfile::kRequestReply, {}, options);
    if (delivery == "listener") listened = requests.get();
    NmpcRequest request;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(max_seconds);
    while (!stop && std::chrono::steady_clock::now() < until) {
      if (delivery == "listener") {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      if (requests->take_within(request, std::chrono::milliseconds(50))) answer(request);
    }
  } catch (const DdsError& e) {
    std::fprintf(stderr, "dds_echo: %s\n", e.what());
    return 1;
  }
  return 0;
}
