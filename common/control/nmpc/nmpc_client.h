#pragma once
// How the governor sees the NMPC: "solve OCP(x, v, warm start) by this deadline, or say why not".
// The in-process client calls the SQP directly; a DDS client sends fg/nmpc/request and waits for
// fg/nmpc/solution. Algorithm 1 is the same code over either.
#include "common/control/nmpc/sqp.h"
#include "common/control/terminal_law.h"

#include <chrono>
#include <cstdint>
#include <string>

namespace fg::control::nmpc {

template <class Model>
struct NmpcRequest {
  std::int64_t seq = 0;  // the control step k
  typename Model::State x;
  typename Model::Reference v;
  Trajectory<Model> warm_start;  // the POSS trajectory
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

template <class Model>
struct NmpcReply {
  bool solved = false;  // the OCP was solved (line 23's "line 20 solved")
  SqpStatus status = SqpStatus::kNonFiniteInput;
  std::string reason;  // why not, when !solved
  Trajectory<Model> solution;
  int sqp_iterations = 0;
  int qp_iterations = 0;
  double solve_seconds = 0.0;
  double kkt_residual = 0.0;
};

template <class Model>
class NmpcClient {
 public:
  virtual ~NmpcClient() = default;
  virtual NmpcReply<Model> solve(const NmpcRequest<Model>& request) = 0;
};

// Calls the SQP in this process. Only a converged SQP counts as solved (the paper: an iteration
// limit is a solver difficulty and sends Algorithm 1 to its fallback).
template <class Model>
class InProcessNmpcClient final : public NmpcClient<Model> {
 public:
  InProcessNmpcClient(const Ocp<Model>& ocp, const SqpSettings& settings, const geometry::ObstacleMap& map)
      : solver_(ocp, settings), map_(&map) {}

  NmpcReply<Model> solve(const NmpcRequest<Model>& request) override {
    const auto start = std::chrono::steady_clock::now();
    const SqpResult<Model> r = solver_.solve(request.x, request.v, request.warm_start, *map_, request.deadline);
    NmpcReply<Model> reply;
    reply.status = r.status;
    reply.solved = r.status == SqpStatus::kConverged;
    reply.reason = reply.solved ? "" : std::string(to_string(r.status)) + (r.detail.empty() ? "" : ": " + r.detail);
    reply.solution = r.trajectory;
    reply.sqp_iterations = r.iterations;
    reply.qp_iterations = r.qp_iterations;
    reply.kkt_residual = r.kkt_residual;
    reply.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return reply;
  }

 private:
  SqpSolver<Model> solver_;
  const geometry::ObstacleMap* map_;
};

}  // namespace fg::control::nmpc
