#pragma once
// The NMPC as the governor sees it across processes: fg/nmpc/request out, fg/nmpc/solution back, by
// the request's deadline. Algorithm 1 calls it exactly as it calls the in-process client. A solution
// answering an older request is ignored; one that does not fit this request (seq, horizon, ξ(0) ≠ x(k),
// dynamics it does not satisfy) is rejected; a dead solver is noticed by liveliness and not waited for.
#include "common/dds/participant.h"
#include "services/common/control_stack.h"
#include "services/common/convert.h"

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace fg::services {

struct NmpcClientCounters {
  std::uint64_t requests = 0;
  std::uint64_t solved = 0;
  std::uint64_t timeouts = 0;         // no answer by the deadline
  std::uint64_t stale = 0;            // answers to older requests, ignored
  std::uint64_t rejected = 0;         // answers that did not fit the request
  std::uint64_t solver_not_alive = 0; // not waited for: no live solution writer
};

class DdsNmpcClient final : public control::nmpc::NmpcClient<Model> {
 public:
  using Clock = std::chrono::steady_clock;
  // `map_version` is read at each request (the governor's current map).
  DdsNmpcClient(const Model& model, dds::Writer<dds::NmpcRequest>& requests, dds::Reader<dds::NmpcSolution>& solutions,
                std::string vehicle_id, std::function<std::uint64_t()> map_version);

  Reply solve(const Request& request) override;

  const NmpcClientCounters& counters() const { return counters_; }
  double last_wait_seconds() const { return last_wait_seconds_; }      // request written → answer taken
  double last_solver_seconds() const { return last_solver_seconds_; }  // the solver's own report

 private:
  // Why `solution` cannot be used for `request`, or empty.
  std::string check(const Request& request, const Trajectory& solution) const;

  const Model* model_;
  dds::Writer<dds::NmpcRequest>* requests_;
  dds::Reader<dds::NmpcSolution>* solutions_;
  std::string vehicle_id_;
  std::function<std::uint64_t()> map_version_;
  NmpcClientCounters counters_;
  double last_wait_seconds_ = 0.0;
  double last_solver_seconds_ = 0.0;
};

}  // namespace fg::services
