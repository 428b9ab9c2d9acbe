#include "services/common/run_assembly.h"

#include "services/common/convert.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace fg::services {

namespace {
constexpr std::size_t kParticipantPrefixDigits = 24;  // of a writer's GUID, hex
}  // namespace

void RunAssembler::expect(double sample_time, std::int64_t steps) {
  sample_time_ = sample_time;
  steps_ = steps;
}

void RunAssembler::add(const record::Sample& sample) {
  ++samples_;
  const Stamped stamp{sample.source_time_ns(), sample.receive_time_ns()};
  switch (sample.payload_case()) {
    case record::Sample::kPlantState: {
      dds::PlantState m;
      record::from_proto(sample.plant_state(), &m);
      if (sample_time_ > 0.0) {
        const double expected = static_cast<double>(m.seq) * sample_time_;
        if (m.seq < 0 || m.seq > steps_ || !(std::abs(m.sim_time_s - expected) <= 1e-9 * std::max(1.0, expected))) {
          ++foreign_states_;
          break;
        }
      }
      if (states_.emplace(m.seq, m).second) state_times_[m.seq] = stamp;
      else repeated_states_.insert(m.seq);
      while (states_.count(contiguous_ + 1)) ++contiguous_;
      break;
    }
    case record::Sample::kControlCommand: {
      dds::ControlCommand m;
      record::from_proto(sample.control_command(), &m);
      command_inputs_.push_back(m.u);
      if (commands_.emplace(m.seq, m).second) command_times_[m.seq] = stamp;
      step_commands_[m.seq].emplace_back(m, sample.writer().substr(0, kParticipantPrefixDigits));
      break;
    }
    case record::Sample::kGovernorStatus: {
      dds::GovernorStatus m;
      record::from_proto(sample.governor_status(), &m);
      statuses_[m.seq] = m;
      status_writers_[m.seq] = sample.writer().substr(0, kParticipantPrefixDigits);
      break;
    }
    default:
      break;
  }
}

const dds::ControlCommand* RunAssembler::last_step_command(std::int64_t k) const {
  const auto all = step_commands_.find(k);
  if (all == step_commands_.end() || all->second.empty()) return nullptr;
  if (const auto governor = status_writers_.find(k); governor != status_writers_.end())
    for (const auto& [command, writer] : all->second)
      if (writer == governor->second) return &command;
  return &all->second.front().first;
}

control::SimulationResult<Model> RunAssembler::result(const config::LoadedScenario& scenario) const {
  const model::PlanarQuadrotor plant(scenario.vehicle);
  const double ts = scenario.governor.sample_time;
  const Model fine(plant, ts / scenario.plant_substeps, 1);
  const geometry::ObstacleMap truth = scenario.make_map();
  control::SafetyChecker<Model> checker(plant, truth);
  control::SimulationResult<Model> out;
  const std::int64_t last = contiguous_steps();
  for (std::int64_t k = 0; k <= last; ++k) {
    control::SimulationStep<Model> step;
    step.k = static_cast<int>(k);
    step.t = static_cast<double>(k) * ts;
    step.x = state_from(states_.at(k).x, "recorded state");
    if (states_.count(k + 1)) step.u = input_from(states_.at(k + 1).u_applied, "recorded applied input");
    else if (const dds::ControlCommand* c = last_step_command(k))  // as the plant would apply it (saturated)
      step.u = input_from(c->u, "recorded command").cwiseMax(plant.input_lower()).cwiseMin(plant.input_upper());
    else step.u = plant.equilibrium_input(plant.reference_of_state(step.x));
    if (auto s = statuses_.find(k); s != statuses_.end()) {
      step.record = record_from(s->second);
    } else {
      step.record.k = step.k;
      step.record.source = control::CommandSource::kFailsafe;
      step.record.reason = "no governor status recorded for this step";
      if (auto c = commands_.find(k); c != commands_.end()) {
        step.record.v = from_vec3(c->second.v);
        step.record.source = source_from(c->second.source);
      }
    }
    checker.applied(step.u);
    if (k < last) control::integrate_sample<Model>(fine, scenario.plant_substeps, step.x, step.u, &checker);
    else checker.check(step.x, step.u);
    out.steps.push_back(std::move(step));
  }
  out.safety = checker.tally();
  return out;
}

record::RunSummary RunAssembler::summary(const config::LoadedScenario& scenario, const std::string& controller,
                                         int horizon, const std::string& mode, const std::string& vendor) const {
  const control::SimulationResult<Model> run = result(scenario);
  const model::PlanarQuadrotor plant(scenario.vehicle);
  const Model model(plant, scenario.governor.sample_time, scenario.model_substeps);
  record::RunSummary s = record::summarize<Model>(scenario, run, model, scenario.make_map(), controller, horizon, mode);
  if (vendor.empty()) s.mutable_vendor()->set_null_value(google::protobuf::NULL_VALUE);  // not recorded
  else s.mutable_vendor()->set_string_value(vendor);
  s.set_foreign_states(static_cast<std::int64_t>(foreign_states_));
  // Commands outside the actuator limits of (27), which the plant saturated: not the governor's
  // (its inputs are within them, to the QP's tolerance).
  constexpr double kLimitTolerance = 1e-6;
  std::int64_t outside = 0;
  for (const auto& u : command_inputs_) {
    bool out = u.size() != static_cast<std::size_t>(Model::kInputs);
    for (std::size_t i = 0; !out && i < u.size(); ++i)
      out = !(u[i] >= plant.input_lower()(static_cast<Eigen::Index>(i)) - kLimitTolerance &&
              u[i] <= plant.input_upper()(static_cast<Eigen::Index>(i)) + kLimitTolerance);
    outside += out ? 1 : 0;
  }
  s.mutable_safety()->set_commands_outside_limits(outside);
  std::vector<double> total, solver, transport, latency, cycle;
  for (const auto& step : run.steps) {
    const auto status = statuses_.find(step.k);
    if (status != statuses_.end()) {
      total.push_back(1e3 * status->second.total_time_s);
      solver.push_back(1e3 * status->second.nmpc_time_s);
      transport.push_back(1e3 * status->second.transport_time_s);
    }
    const auto state = state_times_.find(step.k);
    const auto command = command_times_.find(step.k);
    // Both writers' source times (one host, one clock): the recorder's receive times are its take
    // times, up to a poll period late, so they would measure the recorder, not the loop. A state the
    // plant wrote again before its command came (state 0, until every reader has it and the loop is
    // closed; a state whose command is late, every 250 ms) waited for the start or for the
    // governor, not on the loop: its step is left out of the latency and of the cycle.
    const bool repeated = repeated_states_.count(step.k) > 0;
    if (state != state_times_.end() && command != command_times_.end() && state->second.source_ns > 0 &&
        command->second.source_ns > 0 && !repeated)
      latency.push_back(1e-6 * static_cast<double>(command->second.source_ns - state->second.source_ns));
    const auto next_state = state_times_.find(step.k + 1);
    if (mode == "lockstep" && !repeated && state != state_times_.end() && next_state != state_times_.end() &&
        state->second.source_ns > 0 && next_state->second.source_ns > 0)
      cycle.push_back(1e-6 * static_cast<double>(next_state->second.source_ns - state->second.source_ns));
  }
  auto* timing = s.mutable_timing_ms();
  *timing->mutable_total() = record::statistics(total);
  *timing->mutable_nmpc() = record::statistics(solver);
  *timing->mutable_transport() = record::statistics(transport);
  *timing->mutable_command_latency() = record::statistics(latency);
  if (!cycle.empty()) *timing->mutable_cycle() = record::statistics(cycle);
  return s;
}

}  // namespace fg::services
