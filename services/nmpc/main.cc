// fg_nmpc: the stateless OCP solver behind fg/nmpc/request → fg/nmpc/solution (nmpc_service.h).
// It solves with the obstacle map version the request names and says which version it used, on
// the DDS thread that delivered the request. Its --inject-* flags (off by default) make it a
// faulty solver.
#include "services/common/runtime.h"
#include "services/nmpc/answer_faults.h"
#include "services/nmpc/nmpc_service.h"

namespace fg::services {
namespace {

AnswerFaultSettings fault_settings(const cli::Args& args) {
  AnswerFaultSettings s;
  if (args.has("inject-latency-ms")) parse_latency(args.get("inject-latency-ms"), &s);
  if (args.has("inject-drop")) parse_drop(args.get("inject-drop"), &s);
  if (args.has("inject-corrupt")) parse_corruption(args.get("inject-corrupt"), &s);
  if (args.has("inject-window")) {
    parse_window(args.get("inject-window"), &s);
    if (!s.any())
      throw cli::UsageError(
          "--inject-window: bounds --inject-latency-ms, --inject-drop or --inject-corrupt; none is given");
  }
  const int seed = args.get_int("inject-seed");
  if (seed < 0) throw cli::UsageError("--inject-seed: must be >= 0");
  s.seed = static_cast<unsigned>(seed);
  return s;
}

int nmpc_main(int argc, char** argv) {
  auto options = standard_options();
  options.push_back({"inject-latency-ms", "A[-B]", "fault injection: answer A ms late (uniform in A..B)", ""});
  options.push_back({"inject-drop", "P", "fault injection: drop each answer with probability P", ""});
  options.push_back({"inject-corrupt", "P:KIND",
                     "fault injection: corrupt a solved answer with probability P (nan | seq | collide)", ""});
  options.push_back({"inject-window", "A[-B]",
                     "fault injection acts on the requests of simulated time [A, B) s only (seq x Ts)", ""});
  options.push_back({"inject-seed", "N", "seed of the injected faults", "1"});
  cli::Args args("fg_nmpc",
                 "The NMPC service: solves OCP (7)/(28) with the SQP (Appendix A) for every\n"
                 "fg/nmpc/request and answers on fg/nmpc/solution with the solution, its status and\n"
                 "the obstacle map version it used.",
                 options);
  if (!args.parse(argc, argv, 1)) return cli::kOk;
  AnswerFaults faults(fault_settings(args));
  ServiceContext c = make_context(args, "nmpc");
  if (faults.enabled()) FG_LOG_WARN("fault injection on: %s", fault_settings(args).describe().c_str());
  auto& p = *c.participant;
  auto solutions = p.writer<dds::NmpcSolution>(dds::topics::kNmpcSolution, dds::QosProfile::kRequestReply,
                                               trajectory_writer_options());
  NmpcService service(c.scenario, c.vehicle_id, writer_service(p, c.run_id), faults);
  // The readers after the service, so that they go first; each delivery is answered on its thread.
  auto maps = p.reader<dds::ObstacleMap>(dds::topics::kObstacles, dds::QosProfile::kLatched, {},
                                         {c.vehicle_id, [&service] { service.on_maps(); }});
  // Unwatched: the solver answers whoever asks; it never asks whether its client lives.
  auto requests =
      p.reader<dds::NmpcRequest>(dds::topics::kNmpcRequest, dds::QosProfile::kRequestReply, unwatched_reader_options(),
                                 {c.vehicle_id, [&service] { service.on_requests(); }});
  service.attach(*maps, *requests, *solutions);
  while (!stop_requested()) service.serve_expired();
  service.report();
  service.detach();
  return cli::kOk;
}

}  // namespace
}  // namespace fg::services

int main(int argc, char** argv) { return fg::services::run_service("fg_nmpc", argc, argv, fg::services::nmpc_main); }
