#pragma once
// The controllers, named once, and one factory for `fgctl sim`/`run` and fg_governor: "fg-nmpc"
// (Algorithm 1), "nmpc" (the NMPC alone, v = r, as an ungoverned NMPC) and "erg-psc" (the first
// column of Table I, which asks no NMPC).
#include "common/control/controller.h"
#include "common/control/nmpc/nmpc_client.h"
#include "common/control/tuning.h"
#include "common/geometry/obstacle_map.h"
#include "services/common/control_stack.h"

#include <chrono>
#include <memory>
#include <optional>
#include <string>

namespace fg::services {

enum class ControllerKind {
  kFgNmpc,  // "fg-nmpc": Algorithm 1
  kNmpc,    // "nmpc": the NMPC alone, v = r
  kErgPsc,  // "erg-psc": Table I's first column, which asks no NMPC
};

// The kind `name` names; nullopt for any other name.
std::optional<ControllerKind> controller_kind(const std::string& name);
// As controller_kind(); for any other name throws cli::UsageError "<command>: unknown controller
// '<name>' (known: ...)".
ControllerKind controller_option(const std::string& name, const std::string& command);
const char* controller_name(ControllerKind kind);
bool uses_nmpc(ControllerKind kind);
// "fg-nmpc, nmpc, erg-psc": for messages.
const char* known_controllers();

struct ControllerOptions {
  std::chrono::steady_clock::duration nmpc_budget = std::chrono::steady_clock::duration::max();  // fg-nmpc's per step
  int degraded_after = 0;  // fg-nmpc: degraded mode after this many consecutive solver failures; 0: off
};

// The controller of `kind` over `map` (the vehicle's, kept up to date by the caller), asking
// `client` (unused by erg-psc) with horizon `horizon`.
std::unique_ptr<control::Controller<Model>> make_controller(ControllerKind kind, const ControlStack& stack,
                                                            const geometry::ObstacleMap& map,
                                                            const control::GovernorTuning& tuning,
                                                            control::nmpc::NmpcClient<Model>& client, int horizon,
                                                            const ControllerOptions& options = {});

}  // namespace fg::services
