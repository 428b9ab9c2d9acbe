#include "common/control/nmpc/sqp.h"

namespace fg::control::nmpc {

const char* to_string(SqpStatus status) {
  switch (status) {
    case SqpStatus::kConverged:
      return "converged";
    case SqpStatus::kIterationLimit:
      return "iteration_limit";
    case SqpStatus::kQpFailure:
      return "qp_failure";
    case SqpStatus::kLineSearchFailure:
      return "line_search_failure";
    case SqpStatus::kNonFiniteInput:
      return "non_finite_input";
    case SqpStatus::kDeadline:
      return "deadline";
  }
  return "unknown";
}

}  // namespace fg::control::nmpc
