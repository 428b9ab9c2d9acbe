#include "common/control/qp/ipm_solver.h"
#include "common/control/qp/qp_problem.h"
#include "common/control/qp/qp_types.h"

#include <algorithm>

namespace fg::control::qp {

bool Dimensions::valid() const {
  const auto negative = [](int rows) { return rows < 0; };
  return !soft_rows.empty() && soft_rows.size() == hard_rows.size() &&
         std::none_of(soft_rows.begin(), soft_rows.end(), negative) &&
         std::none_of(hard_rows.begin(), hard_rows.end(), negative);
}

Dimensions Dimensions::uniform(int horizon, int soft_rows, int hard_rows) {
  Dimensions dims;
  const auto stages = static_cast<std::size_t>(std::max(horizon, 0)) + 1;
  dims.soft_rows.assign(stages, soft_rows);
  dims.hard_rows.assign(stages, hard_rows);
  return dims;
}

const char* to_string(Status status) {
  switch (status) {
    case Status::kSolved:
      return "solved";
    case Status::kMaxIterations:
      return "max_iterations";
    case Status::kPrimalInfeasible:
      return "primal_infeasible";
    case Status::kDualInfeasible:
      return "dual_infeasible";
    case Status::kNumericalFailure:
      return "numerical_failure";
    case Status::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

template class IpmSolver<6, 2>;
template class IpmSolver<4, 2>;
template class IpmSolver<3, 1>;

}  // namespace fg::control::qp
