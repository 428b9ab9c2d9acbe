#pragma once
// The NMPC as the governor sees it across processes: fg/nmpc/request out, fg/nmpc/solution back, by
// the request's deadline. Algorithm 1 calls it exactly as it calls the in-process client. Every
// answer is validated before use (seq, finite, map version, ξ(0) = x(k), input bounds, constraints
// along ξ, dynamics); the first valid answer to the current request wins, so several NMPC replicas
// may answer at once. A solver the vendor reports not alive (liveliness lost, or not yet asserted
// a grace after it matched), or none matched at all (a killed one, once its lease ended), is not
// waited for: it is only probed, its request written and answers awaited briefly: an answer is
// proof of life, and hand-back need not wait for the vendor's own liveliness to return.
// Two ways to use it: solve() blocks until the reply (the NmpcClient of Controller::step); or
// start(), then on_answer() for each answer taken and on_time() when next_check() comes, for a
// caller that takes the answers on the thread that delivers them (fg_governor). These three never
// call the solutions reader: the caller takes the answers and the reader's status itself, outside
// any lock it holds around them (Fast DDS holds the reader's own lock while it delivers).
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
  std::uint64_t timeouts = 0;          // no valid answer by the deadline
  std::uint64_t stale = 0;             // answers to older requests that were never answered, ignored
  std::uint64_t duplicates = 0;        // further answers to an already answered request (replicas), ignored
  std::uint64_t resent = 0;            // requests written again, unanswered after 250 ms
  std::uint64_t rejected = 0;          // answers that did not fit the request
  std::uint64_t solver_not_alive = 0;  // not waited for: no live solution writer, only probed
};

// Tolerances of the validation of an answer against the request and the governor's map.
struct SolutionTolerances {
  // |ξ(0) − x(k)|∞, relative to max(1, |x(k)|∞) (7b): the SQP stops with its equalities met to
  // SqpSettings::dynamics_tolerance (1e-8, ℓ1 over all of them), so a tighter check refuses converged answers.
  double initial_state = 1e-8;
  double dynamics = 1e-6;      // |f(ξ(i), μ(i)) − ξ(i+1)|∞, relative (7c)
  double input_bounds = 1e-6;  // μ outside [u_min, u_max], relative to max(1, |bound|)
  double clearance_m = 1e-3;   // signed distance of ξ(i) to the governor's map, >= −this (softened (7e))
  double state_bounds = 1e-3;  // ξ(i) outside the state bounds (|ẏ|, |ż|, ...), relative (softened (7d))
};

class DdsNmpcClient final : public control::nmpc::NmpcClient<Model> {
 public:
  using Clock = std::chrono::steady_clock;
  // `map` is the governor's current map and `map_version` its version, both read at each request.
  // `new_solver_grace`: how long after more solvers matched a solver not (yet) reported alive is
  // still waited for (Fast DDS counts a writer alive only once it has written or asserted its
  // liveliness, at the latest a quarter lease after it matched; Cyclone once it matched).
  DdsNmpcClient(const Model& model, dds::Writer<dds::NmpcRequest>& requests, dds::Reader<dds::NmpcSolution>& solutions,
                std::string vehicle_id, const geometry::ObstacleMap& map, std::function<std::uint64_t()> map_version,
                SolutionTolerances tolerances = {},
                std::chrono::nanoseconds new_solver_grace = std::chrono::milliseconds(500));

  Reply solve(const Request& request) override;

  // Writes the request; a reply at once if it cannot be made (no time left). `solvers`: the
  // solutions reader's status now.
  std::optional<Reply> start(const Request& request, const dds::ReaderStatus& solvers);
  // An answer taken from the solutions reader (of any request): the reply if it ends the one in flight.
  std::optional<Reply> on_answer(const dds::NmpcSolution& answer, const dds::ReaderStatus& solvers);
  // Time passed: the reply if the deadline (or the solver's absence) ends the request; writes it
  // again when unanswered for long. Due at next_check() at the latest; earlier calls do no harm.
  std::optional<Reply> on_time(const dds::ReaderStatus& solvers);
  bool in_flight() const { return in_flight_.has_value(); }
  Clock::time_point next_check() const;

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
  // Why no solver is waited for, or empty while one is; notes when more solvers matched.
  std::string reported_dead(const dds::ReaderStatus& solvers);
  // Ends the request in flight with `reply`.
  Reply end(Reply reply);
  // The request in flight ends with an answer of it (its wait and the solver's time are known).
  Reply answered(Reply reply);
  // Ends it without a solution: the valid unsolved answer, else the last rejection, else the deadline.
  Reply without_solution();
  // Ends it at its deadline: as without_solution() after answers to it, else as timed out.
  Reply at_deadline();

  struct InFlight {
    Request request;
    dds::NmpcRequest message;
    std::uint64_t map_version = 0;
    double budget_s = 0.0;
    Clock::time_point sent, last_sent, deadline;
    bool probing = false;           // only probed: no solver alive by its vendor's word
    int answers = 0;                // to this request, valid or not
    std::optional<Reply> unsolved;  // a valid answer saying the solver did not solve
    std::string rejection;          // why the last invalid answer was rejected
  };

  const Model* model_;
  dds::Writer<dds::NmpcRequest>* requests_;
  dds::Reader<dds::NmpcSolution>* solutions_;
  std::string vehicle_id_;
  const geometry::ObstacleMap* map_;
  std::function<std::uint64_t()> map_version_;
  SolutionTolerances tolerances_;
  std::optional<InFlight> in_flight_;
  std::optional<std::int64_t> last_answered_seq_;
  std::optional<Clock::time_point> last_heard_;  // when the last answer of any seq was taken
  std::chrono::nanoseconds new_solver_grace_;
  int matched_seen_ = 0;                           // solution writers matched, as last seen
  std::optional<Clock::time_point> more_matched_;  // when more of them were seen matched than before
  NmpcClientCounters counters_;
  double last_wait_seconds_ = 0.0;
  double last_solver_seconds_ = 0.0;
};

}  // namespace fg::services
