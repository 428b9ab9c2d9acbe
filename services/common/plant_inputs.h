#pragma once
// What the plant (fg_plant_sim) applies: a command saturated to the actuator limits, and at a step
// without a command in time, the failsafe.
#include "common/control/terminal_law.h"
#include "common/dds/messages.h"
#include "services/common/control_stack.h"
#include "services/common/convert.h"

#include <cstdint>
#include <optional>

namespace fg::services {

// A motor cannot exceed its thrust: u clamped to the input bounds of (27). Commands outside them
// are counted, and the first few logged.
class ActuatorLimits {
 public:
  explicit ActuatorLimits(const model::PlanarQuadrotor& plant) : plant_(&plant) {}
  Model::Input apply(std::int64_t seq, const Model::Input& u);
  std::uint64_t outside() const { return outside_; }

 private:
  const model::PlanarQuadrotor* plant_;
  std::uint64_t outside_ = 0;
};

enum class Failsafe {
  kBackup,  // the governor's last backup, then the PSC toward its last v (the default)
  kHover,   // the PSC (29) hover at the position where the failsafe began
  kHold,    // the last command held
};

// The failsafe of a step without a command. Beyond the paper, kBackup: the plant flies the shifted
// safe trajectory the governor's last command carried, u = μ(j) + K(ξ(j) − x) saturated (lines
// 31-34 with v held), and past its end the PSC (29) toward that command's v: what the governor
// itself would have fallen back to, so a governor that dies leaves the vehicle on a proven-safe
// path rather than hovering at a point it is flying through. Without a backup (ERG+PSC), the PSC
// toward the last v; before any command, the hover. `x`: the plant's state, read when called.
class PlantFailsafe {
 public:
  PlantFailsafe(Failsafe kind, const model::PlanarQuadrotor& plant, const control::TerminalLaw<Model>& psc,
                const Model::State& x)
      : kind_(kind), plant_(&plant), psc_(&psc), x_(&x) {}

  const char* name() const;
  // Step `seq` had `command`, applied now: the failsafe is off, and the command's backup (if its
  // sizes fit the model; else it is dropped and counted) and v are what it flies from step seq + 1.
  void commanded(const dds::ControlCommand& command);
  // Step k is late (its command has not come in time, the command timeout not yet up): kBackup flies
  // the backup already; the others hold `last`, the zero-order hold.
  Model::Input late(int k, const Model::Input& last) const;
  // Step k has had no command for the command timeout: the failsafe, on until a command comes.
  Model::Input input(int k, const Model::Input& last);
  bool on() const { return on_; }
  std::uint64_t unusable_backups() const { return unusable_backups_; }

 private:
  Model::Input backup_input(int k) const;  // kBackup's input of step k

  const Failsafe kind_;
  const model::PlanarQuadrotor* plant_;
  const control::TerminalLaw<Model>* psc_;
  const Model::State* x_;
  std::optional<Trajectory> backup_;   // the last command's: states[0] is the prediction of step first_
  std::int64_t first_ = 0;             // the step the backup begins at
  std::optional<Model::Reference> v_;  // the last command's v
  std::optional<Model::Reference> hover_at_;
  bool on_ = false;
  std::uint64_t unusable_backups_ = 0;
};

}  // namespace fg::services
