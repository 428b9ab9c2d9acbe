#include "services/common/controllers.h"

#include "common/cli/args.h"
#include "common/control/erg_psc.h"
#include "common/control/fg_nmpc.h"

#include <stdexcept>
#include <string>

namespace fg::services {

namespace {

struct NamedKind {
  ControllerKind kind;
  const char* name;
};
constexpr NamedKind kControllers[] = {
    {ControllerKind::kFgNmpc, "fg-nmpc"}, {ControllerKind::kNmpc, "nmpc"}, {ControllerKind::kErgPsc, "erg-psc"}};

}  // namespace

std::optional<ControllerKind> controller_kind(const std::string& name) {
  for (const auto& c : kControllers)
    if (name == c.name) return c.kind;
  return std::nullopt;
}

ControllerKind controller_option(const std::string& name, const std::string& command) {
  const auto kind = controller_kind(name);
  if (!kind)
    throw cli::UsageError(command + ": unknown controller '" + name + "' (known: " + known_controllers() + ")");
  return *kind;
}

const char* controller_name(ControllerKind kind) {
  for (const auto& c : kControllers)
    if (kind == c.kind) return c.name;
  return "?";
}

bool uses_nmpc(ControllerKind kind) { return kind != ControllerKind::kErgPsc; }

const char* known_controllers() {
  static const std::string names = [] {
    std::string all;
    for (const auto& c : kControllers) all += (all.empty() ? "" : ", ") + std::string(c.name);
    return all;
  }();
  return names.c_str();
}

std::unique_ptr<control::Controller<Model>> make_controller(ControllerKind kind, const ControlStack& stack,
                                                            const geometry::ObstacleMap& map,
                                                            const control::GovernorTuning& tuning,
                                                            control::nmpc::NmpcClient<Model>& client, int horizon,
                                                            const ControllerOptions& options) {
  switch (kind) {
    case ControllerKind::kErgPsc:
      return std::make_unique<control::ErgPsc<Model>>(stack.law, map, tuning);
    case ControllerKind::kFgNmpc: {
      auto fg_nmpc =
          std::make_unique<control::FgNmpc<Model>>(stack.law, map, tuning, client, horizon, options.nmpc_budget);
      if (options.degraded_after > 0) fg_nmpc->enable_degraded_mode(options.degraded_after);
      return fg_nmpc;
    }
    case ControllerKind::kNmpc:
      return std::make_unique<control::UngovernedNmpc<Model>>(stack.law, client, horizon);
  }
  throw std::invalid_argument("make_controller: no such controller kind");
}

}  // namespace fg::services
