#pragma once
// What every closed-loop controller of the simulator (ERG+PSC, FG-NMPC, NMPC alone) offers, and the
// record each control step leaves: the decision it took and why.
#include "common/control/governor/dynamic_safety_margin.h"
#include "common/control/nmpc/nmpc_client.h"

#include <Eigen/Core>

#include <optional>
#include <stdexcept>
#include <string>

namespace fg::control {

// Origin of the applied command (trajectory.csv `source`).
enum class CommandSource { kInit, kNmpc, kFallback, kPsc, kFailsafe };
const char* command_source_name(CommandSource source);

// The branch of Algorithm 1 a step took.
enum class Decision {
  kInit,                // k = 0 (lines 1-8)
  kApplied,             // v(k) moved and its command applied (lines 24-29)
  kHeld,                // v(k) = v(k−1) because Δ⁺ ρ gave no motion (v at r, or Δ⁺ = 0); command applied
  kStaticInadmissible,  // no v(k) ∈ V_δ within l̄ tries (lines 36-40)
  kDynamicCheckFailed,  // Δ(ξᶜ(N|k+1), v(k)) < 0 (line 23 false, lines 30-35)
  kSolverFailed,        // the NMPC did not solve (line 23 false, lines 30-35)
  kUngoverned,          // NMPC without governor: v = r
};
const char* decision_name(Decision decision);
constexpr int kDecisionCount = 7;

struct StepRecord {
  int k = 0;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // applied auxiliary reference (world position)
  Eigen::Vector3d r = Eigen::Vector3d::Zero();  // target
  double kappa = 0.0;                           // κ(k+1) after the step
  DsmParts dsm;                                 // line 10: Δ(ξ(N|k), v(k−1))
  DsmParts dsm_candidate;                       // line 23: Δ(ξᶜ(N|k+1), v(k)), when evaluated
  bool candidate_evaluated = false;
  Decision decision = Decision::kInit;
  std::string reason;
  CommandSource source = CommandSource::kInit;
  int static_iterations = 0;  // l of lines 12-18
  int solver_iterations = 0;  // SQP iterations (NMPC controllers)
  double governor_seconds = 0.0;
  double controller_seconds = 0.0;
};

// What the first half of a step leaves: the NMPC request it makes, or, when it makes none, the command.
template <class Model>
struct StepStart {
  std::optional<nmpc::NmpcRequest<Model>> request;     // to be answered through finish()
  typename Model::Input input = Model::Input::Zero();  // the command, when there is no request
};

template <class Model>
class Controller {
 public:
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Reply = nmpc::NmpcReply<Model>;
  virtual ~Controller() = default;
  virtual void reset(const State& x0) = 0;
  // The command for state x(k) under target r(k) (world position of the target), the NMPC asked
  // (at most once) through the controller's own client, which blocks until it answers.
  virtual Input step(int k, const State& x, const Eigen::Vector3d& r, StepRecord& record) = 0;

  // The same step in two halves around its NMPC request, for a caller that does not block on the
  // NMPC (fg_governor resumes the step on the thread that delivers the answer): begin() runs it up
  // to the request; if it made one, finish() runs the rest from the reply. `record` is the same
  // object for both halves. A controller that asks no NMPC finishes the step in begin().
  virtual StepStart<Model> begin(int k, const State& x, const Eigen::Vector3d& r, StepRecord& record) {
    StepStart<Model> start;
    start.input = step(k, x, r, record);
    return start;
  }
  virtual Input finish(const Reply& reply, StepRecord& record) {
    (void)reply;
    (void)record;
    throw std::logic_error("Controller::finish without a request from begin()");
  }

  // Where the map is what a sensor has seen: the ball of `radius` about `centre` it has seen all of
  // (DynamicSafetyMargin::set_known_region), for the steps from now on; radius <= 0: the whole map is
  // known. A controller without a safety margin ignores it.
  virtual void set_known_region(const Eigen::Vector3d& centre, double radius) {
    (void)centre;
    (void)radius;
  }

  // After a step: the backup the next steps fall back to (lines 27-28 / 31-34), from x(k+1) on; the
  // plant flies it when commands stop. nullptr for a controller that keeps none.
  virtual const Trajectory<Model>* backup() const { return nullptr; }
};

}  // namespace fg::control
