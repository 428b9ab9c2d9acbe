#pragma once
// The NMPC as the governor sees it across processes: fg/nmpc/request out, fg/nmpc/solution back, by
// the request's deadline. Algorithm 1 calls it exactly as it calls the in-process client. Every
// answer is validated before use (seq, finite, map version, ξ(0) = x(k), input bounds, constraints
// along ξ, dynamics); the first valid answer to the current request wins, so several NMPC replicas
// may answer at once. A solver the vendor reports not alive (liveliness lost), or none matched at
// all (a killed one, once its lease ended), is not waited for: it is only probed, its request written and answers awaited briefly: an answer is proof of life, and
// hand-back need not wait for the vendor's own liveliness to return.
#include "common/dds/participant.h"
#include "common/geometry/obstacle_map.h"
#include "services/common/control_stack.h"
#include "services/common/convert.h"

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace fg::services {

struct NmpcClientCounters {
  std::uint64_t requests = 0;
  std::uint64_t solved = 0;
  std::uint64_t timeouts = 0;         // no valid answer by the deadline
  std::uint64_t stale = 0;            // answers to older requests that were never answered, ignored
  std::uint64_t duplicates = 0;       // further answers to an already answered request (replicas), ignored
  std::uint64_t resent = 0;           // requests written again, unanswered after 250 ms
  std::uint64_t rejected = 0;         // answers that did not fit the request
  std::uint64_t solver_not_alive = 0; // not waited for: no live solution writer, only probed
};

// Tolerances of the validation of an answer against the request and the governor's map.
struct SolutionTolerances {
  double initial_state = 1e-9;   // |ξ(0) − x(k)|∞, relative to max(1, |x(k)|∞) (7b)
  double dynamics = 1e-6;        // |f(ξ(i), μ(i)) − ξ(i+1)|∞, relative (7c)
  double input_bounds = 1e-6;    // μ outside [u_min, u_max], relative to max(1, |bound|)
  double clearance_m = 1e-3;     // signed distance of ξ(i) to the governor's map, >= −this (softened (7e))
  double state_bounds = 1e-3;    // ξ(i) outside the state bounds (|ẏ|, |ż|, ...), relative (softened (7d))
};

class DdsNmpcClient final : public control::nmpc::NmpcClient<Model> {
 public:
  using Clock = std::chrono::steady_clock;
  // `map` is the governor's current map and `map_version` its version, both read at each request.
  DdsNmpcClient(const Model& model, dds::Writer<dds::NmpcRequest>& requests, dds::Reader<dds::NmpcSolution>& solutions,
                std::string vehicle_id, const geometry::ObstacleMap& map, std::function<std::uint64_t()> map_version,
                SolutionTolerances tolerances = {});

  Reply solve(const Request& request) override;

  const NmpcClientCounters& counters() const { return counters_; }
  double last_wait_seconds() const { return last_wait_seconds_; }      // request written → answer taken
  double last_solver_seconds() const { return last_solver_seconds_; }  // the solver's own report

 private:
  // Why the solved `answer` cannot be used for `request` (sent with map version `map_version`), or empty.
  std::string check(const Request& request, std::uint64_t map_version, const dds::NmpcSolution& answer,
                    const Trajectory& solution) const;
  // The answer's reply if it is a valid one for `request`; else why not in `reason`.
  std::optional<Reply> accept(const Request& request, std::uint64_t map_version, const dds::NmpcSolution& answer,
                              std::string* reason);

  const Model* model_;
  dds::Writer<dds::NmpcRequest>* requests_;
  dds::Reader<dds::NmpcSolution>* solutions_;
  std::string vehicle_id_;
  const geometry::ObstacleMap* map_;
  std::function<std::uint64_t()> map_version_;
  SolutionTolerances tolerances_;
  std::optional<std::int64_t> last_answered_seq_;
  std::optional<Clock::time_point> last_heard_;  // when the last answer of any seq was taken
  NmpcClientCounters counters_;
  double last_wait_seconds_ = 0.0;
  double last_solver_seconds_ = 0.0;
};

}  // namespace fg::services
