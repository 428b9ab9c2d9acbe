#include "services/common/plant_inputs.h"

#include "services/common/runtime.h"

namespace fg::services {

namespace {
constexpr std::uint64_t kLoggedOutside = 5;  // commands outside the limits logged one by one
}  // namespace

Model::Input ActuatorLimits::apply(std::int64_t seq, const Model::Input& u) {
  const Model::Input saturated = u.cwiseMax(plant_->input_lower()).cwiseMin(plant_->input_upper());
  if (saturated != u) {
    if (++outside_ <= kLoggedOutside)
      FG_LOG_WARN("command %lld outside the actuator limits: [%g, %g] saturated to [%g, %g]%s",
                  static_cast<long long>(seq), u(0), u(1), saturated(0), saturated(1),
                  outside_ == kLoggedOutside ? " (further ones are counted only)" : "");
  }
  return saturated;
}

const char* PlantFailsafe::name() const {
  switch (kind_) {
    case Failsafe::kBackup:
      return "backup";
    case Failsafe::kHover:
      return "hover";
    case Failsafe::kHold:
      return "hold";
  }
  return "backup";
}

void PlantFailsafe::commanded(const dds::ControlCommand& command) {
  if (on_) FG_LOG_WARN("step %lld: commands again; failsafe off", static_cast<long long>(command.seq));
  on_ = false;
  hover_at_.reset();
  v_ = plant_->reference_from_position(Eigen::Vector3d(command.v[0], command.v[1], command.v[2]));
  backup_.reset();
  first_ = command.seq + 1;
  if (command.backup_inputs.empty()) return;
  const std::size_t steps = command.backup_inputs.size() / Model::kInputs;
  try {
    backup_ = unflatten(command.backup_states, command.backup_inputs, static_cast<int>(steps));
  } catch (const ConversionError& e) {
    if (++unusable_backups_ == 1)
      FG_LOG_WARN("command %lld: backup dropped: %s", static_cast<long long>(command.seq), e.what());
  }
}

Model::Input PlantFailsafe::backup_input(int k) const {
  const std::int64_t j = k - first_;
  if (backup_ && j >= 0 && j < backup_->horizon()) {  // lines 32 / 38: u = μ(j) + K(ξ(j) − x), saturated
    const auto i = static_cast<std::size_t>(j);
    const Model::Input u = backup_->inputs[i] + psc_->gain() * (backup_->states[i] - *x_);
    return u.cwiseMax(plant_->input_lower()).cwiseMin(plant_->input_upper());
  }
  return (*psc_)(*x_, *v_);  // (29) toward the held v, saturated
}

Model::Input PlantFailsafe::late(int k, const Model::Input& last) const {
  return kind_ == Failsafe::kBackup && v_ ? backup_input(k) : last;
}

Model::Input PlantFailsafe::input(int k, const Model::Input& last) {
  const bool flies_backup = kind_ == Failsafe::kBackup && v_;
  if (!on_) {
    on_ = true;
    hover_at_ = plant_->reference_of_state(*x_);
    if (flies_backup) {
      const std::int64_t left = backup_ ? std::max<std::int64_t>(0, backup_->horizon() - (k - first_)) : 0;
      FG_LOG_WARN(
          "failsafe from step %d: the governor's backup (%lld more steps), then the PSC toward v = [%.3f, %.3f]", k,
          static_cast<long long>(left), (*v_)(0), (*v_)(1));
    } else {
      FG_LOG_WARN("failsafe from step %d: %s at [%.3f, %.3f]", k,
                  kind_ == Failsafe::kHold ? "the last command held" : "PSC hover", (*hover_at_)(0), (*hover_at_)(1));
    }
  }
  if (flies_backup) return backup_input(k);
  return kind_ == Failsafe::kHold ? last : (*psc_)(*x_, *hover_at_);  // (29), saturated
}

}  // namespace fg::services
