#include "common/control/controller.h"

namespace fg::control {

const char* command_source_name(CommandSource source) {
  switch (source) {
    case CommandSource::kInit:
      return "init";
    case CommandSource::kNmpc:
      return "nmpc";
    case CommandSource::kFallback:
      return "fallback";
    case CommandSource::kPsc:
      return "psc";
    case CommandSource::kFailsafe:
      return "failsafe";
  }
  return "unknown";
}

const char* decision_name(Decision decision) {
  switch (decision) {
    case Decision::kInit:
      return "init";
    case Decision::kApplied:
      return "applied";
    case Decision::kHeld:
      return "held";
    case Decision::kStaticInadmissible:
      return "fallback_static_inadmissible";
    case Decision::kDynamicCheckFailed:
      return "fallback_dsm_negative";
    case Decision::kSolverFailed:
      return "fallback_solver_failed";
    case Decision::kUngoverned:
      return "ungoverned";
  }
  return "unknown";
}

}  // namespace fg::control
